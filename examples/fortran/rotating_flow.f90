! A Fortran host with its own fluid arrays u(nx, ny), v(nx, ny): a rotating flow whose rate
! changes every step, set before each step; particles stepped with drag and collisions in a
! walled box. Writes the count field (and velocity_x) after the last step as raw doubles, the same
! scene as examples/rotating_flow.c. Usage: rotating_flow_f OUTPUT_FILE
program rotating_flow
  use, intrinsic :: iso_c_binding, only: c_double
  use lpm
  use example_host, only: read_output_file, check, frac
  implicit none
  integer, parameter :: nx = 40, ny = 30, particles = 3000, steps = 100
  real(c_double), parameter :: dx = 0.05_c_double, xc = 1.0_c_double, yc = 0.75_c_double
  type(lpm_scene_t) :: scene
  type(lpm_sim_t) :: sim
  real(c_double) :: x(particles), y(particles), vx(particles), vy(particles)
  real(c_double) :: u(nx, ny), v(nx, ny), count(nx, ny), velocity(nx, ny), omega, total
  character(len=1024) :: path
  integer :: p, i, j, step, unit

  call read_output_file('rotating_flow_f', [character(len=93) :: &
       'usage: rotating_flow_f OUTPUT_FILE', &
       '', &
       '3000 particles with Stokes drag and collisions in a walled box, stepped 100 times through a', &
       'rotating flow whose rate changes every step. Writes the count and velocity_x fields after the', &
       'last step to OUTPUT_FILE as raw doubles (the same as rotating_flow and rotating_flow.py).'], path)

  call check(lpm_scene_create(scene), 'scene_create')
  call check(lpm_scene_set(scene, 'lattice.nx', nx), 'lattice.nx')
  call check(lpm_scene_set(scene, 'lattice.ny', ny), 'lattice.ny')
  call check(lpm_scene_set(scene, 'lattice.dx', dx), 'lattice.dx')
  call check(lpm_scene_set(scene, 'lattice.dy', dx), 'lattice.dy')
  call check(lpm_scene_set(scene, 'time.dt', 0.02_c_double), 'time.dt')
  call check(lpm_scene_set(scene, 'particle.diameter', 1e-3_c_double), 'particle.diameter')
  call check(lpm_scene_set(scene, 'particle.density', 2500.0_c_double), 'particle.density')
  call check(lpm_scene_set(scene, 'drag', 'stokes'), 'drag')
  call check(lpm_scene_set(scene, 'collisions', 'on'), 'collisions')
  call check(lpm_scene_set(scene, 'boundary.xlo', 'wall'), 'boundary.xlo')
  call check(lpm_scene_set(scene, 'boundary.xhi', 'wall'), 'boundary.xhi')
  call check(lpm_scene_set(scene, 'boundary.ylo', 'wall'), 'boundary.ylo')
  call check(lpm_scene_set(scene, 'boundary.yhi', 'wall'), 'boundary.yhi')
  call check(lpm_sim_create(scene, sim), 'sim_create')
  call lpm_scene_destroy(scene)

  do p = 1, particles
     x(p) = 0.2_c_double + 1.6_c_double * frac(real(p - 1, c_double) * 0.6180339887498949_c_double)
     y(p) = 0.2_c_double + 1.1_c_double * frac(real(p - 1, c_double) * 0.7548776662466927_c_double)
     vx(p) = 0.3_c_double * (frac(real(p - 1, c_double) * 0.5698402909980532_c_double) - 0.5_c_double)
     vy(p) = 0.3_c_double * (frac(real(p - 1, c_double) * 0.3819660112501051_c_double) - 0.5_c_double)
  end do
  call check(lpm_sim_add_particles(sim, x, y, vx, vy), 'add_particles')

  do step = 0, steps - 1
     omega = 2.0_c_double * (1.0_c_double + 0.5_c_double * real(step, c_double) / real(steps, c_double))
     do j = 1, ny
        do i = 1, nx
           u(i, j) = -omega * ((real(j - 1, c_double) + 0.5_c_double) * dx - yc)
           v(i, j) = omega * ((real(i - 1, c_double) + 0.5_c_double) * dx - xc)
        end do
     end do
     call check(lpm_sim_set_fluid_velocity(sim, u, v), 'set_fluid_velocity')
     call check(lpm_sim_step(sim, 1), 'step')
  end do

  call check(lpm_sim_get_field(sim, 'count', count), 'get_field count')
  call check(lpm_sim_get_field(sim, 'velocity_x', velocity), 'get_field velocity_x')
  open(newunit=unit, file=trim(path), access='stream', form='unformatted', status='replace', action='write')
  write(unit) count, velocity
  close(unit)
  call check(lpm_sim_get_real(sim, 'particles', total), 'get_real')
  print '(a, i0, a, f0.6, a)', 'rotating_flow (Fortran): ', steps, ' steps, ', total, ' particles in the box'
  call lpm_sim_destroy(sim)

end program rotating_flow
