! A 3-D Fortran host with its own fluid arrays u(n, n, n), v(n, n, n), w(n, n, n): particles
! settling from rest through a steady ABC flow in a box periodic in x and y, a wall below and the
! top open, with Schiller-Naumann drag and gravity (0, 0, -9.81). The same scene as
! examples/settling_3d.c; writes the count and velocity_z fields after the last step as raw
! doubles (what settling_3d --fields writes). Usage: settling_3d_f OUTPUT_FILE
program settling_3d
  use, intrinsic :: iso_c_binding, only: c_double
  use lpm
  use example_host, only: read_output_file, check, frac
  implicit none
  integer, parameter :: n = 16, particles = 4000, steps = 160
  real(c_double), parameter :: side = 1.0_c_double, dt = 0.05_c_double, amplitude = 0.05_c_double, &
       wavenumber = 6.283185307179586_c_double  ! 2 pi / side
  type(lpm_scene_t) :: scene
  type(lpm_sim_t) :: sim
  real(c_double) :: x(particles), y(particles), z(particles), rest(particles)
  real(c_double) :: u(n, n, n), v(n, n, n), w(n, n, n), count(n, n, n), velocity_z(n, n, n)
  real(c_double) :: s(n), c(n), h, total, out_top
  character(len=1024) :: path
  integer :: p, i, j, k, unit

  call read_output_file('settling_3d_f', [character(len=93) :: &
       'usage: settling_3d_f OUTPUT_FILE', &
       '', &
       '4000 particles settling from rest through a steady ABC flow in a 16^3 box, periodic in x and', &
       'y, a wall below and open above, with Schiller-Naumann drag and gravity, 160 steps. Writes the', &
       'count and velocity_z fields after the last step to OUTPUT_FILE as raw doubles (the same as', &
       'settling_3d --fields and settling_3d.py).'], path)

  h = side / n
  call check(lpm_scene_create(scene), 'scene_create')
  call check(lpm_scene_set(scene, 'lattice.nx', n), 'lattice.nx')
  call check(lpm_scene_set(scene, 'lattice.ny', n), 'lattice.ny')
  call check(lpm_scene_set(scene, 'lattice.nz', n), 'lattice.nz')
  call check(lpm_scene_set(scene, 'lattice.dx', h), 'lattice.dx')
  call check(lpm_scene_set(scene, 'lattice.dy', h), 'lattice.dy')
  call check(lpm_scene_set(scene, 'lattice.dz', h), 'lattice.dz')
  call check(lpm_scene_set(scene, 'time.dt', dt), 'time.dt')
  call check(lpm_scene_set(scene, 'particle.diameter', 5e-4_c_double), 'particle.diameter')
  call check(lpm_scene_set(scene, 'particle.density', 2500.0_c_double), 'particle.density')
  call check(lpm_scene_set(scene, 'drag', 'schiller-naumann'), 'drag')
  call check(lpm_scene_set(scene, 'gravity', 'on'), 'gravity')
  call check(lpm_scene_set(scene, 'boundary.xlo', 'periodic'), 'boundary.xlo')
  call check(lpm_scene_set(scene, 'boundary.xhi', 'periodic'), 'boundary.xhi')
  call check(lpm_scene_set(scene, 'boundary.ylo', 'periodic'), 'boundary.ylo')
  call check(lpm_scene_set(scene, 'boundary.yhi', 'periodic'), 'boundary.yhi')
  call check(lpm_scene_set(scene, 'boundary.zlo', 'wall'), 'boundary.zlo')
  call check(lpm_scene_set(scene, 'boundary.zhi', 'open'), 'boundary.zhi')
  call check(lpm_scene_set(scene, 'boundary.restitution', 0.2_c_double), 'boundary.restitution')
  call check(lpm_sim_create(scene, sim), 'sim_create')
  call lpm_scene_destroy(scene)

  ! the ABC flow at the cell centres, from tables along one axis (as the C host builds them)
  do i = 1, n
     s(i) = sin(wavenumber * ((real(i - 1, c_double) + 0.5_c_double) * h))
     c(i) = cos(wavenumber * ((real(i - 1, c_double) + 0.5_c_double) * h))
  end do
  do k = 1, n
     do j = 1, n
        do i = 1, n
           u(i, j, k) = amplitude * s(k) + amplitude * c(j)
           v(i, j, k) = amplitude * s(i) + amplitude * c(k)
           w(i, j, k) = amplitude * s(j) + amplitude * c(i)
        end do
     end do
  end do
  call check(lpm_sim_set_fluid_velocity(sim, u, v, w), 'set_fluid_velocity')

  do p = 1, particles
     x(p) = side * frac(real(p - 1, c_double) * 0.6180339887498949_c_double)
     y(p) = side * frac(real(p - 1, c_double) * 0.7548776662466927_c_double)
     z(p) = side * (0.5_c_double + 0.45_c_double * frac(real(p - 1, c_double) * 0.5698402909980532_c_double))
  end do
  rest = 0
  call check(lpm_sim_add_particles(sim, x, y, rest, rest, z=z, vz=rest), 'add_particles')
  call check(lpm_sim_step(sim, steps), 'step')

  call check(lpm_sim_get_field(sim, 'count', count), 'get_field count')
  call check(lpm_sim_get_field(sim, 'velocity_z', velocity_z), 'get_field velocity_z')
  open(newunit=unit, file=trim(path), access='stream', form='unformatted', status='replace', action='write')
  write(unit) count, velocity_z
  close(unit)
  call check(lpm_sim_get_real(sim, 'particles', total), 'get_real particles')
  call check(lpm_sim_get_real(sim, 'particles_out_zhi', out_top), 'get_real particles_out_zhi')
  print '(a, i0, a, f0.3, a, f0.3, a)', 'settling_3d (Fortran): ', steps, ' steps; ', total, &
       ' particles in the box, ', out_top, ' out through the top'
  call lpm_sim_destroy(sim)

end program settling_3d
