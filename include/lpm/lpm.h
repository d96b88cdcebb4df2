/**
 * @file lpm.h
 * @brief lumped: the lumped particle model for dense particle-laden flow, with its collision
 * procedure, behind a stable C ABI.
 *
 * This header is the whole contract. Read it top to bottom:
 *
 *   1. A *scene* (::lpm_scene) describes what to simulate: lattice, time step, particles, fluid,
 *      which effects are on. Parameters are set by name (lpm_scene_set(), lpm_scene_set_real())
 *      or read from a text file (lpm_scene_load()). The names and their defaults are listed in
 *      docs/parameters.md and by lpm_scene_parameter_info(); by default a scene is ballistic
 *      transport only.
 *   2. A *simulation* (::lpm_sim) is created from a scene (which is copied: the scene may be
 *      destroyed or changed afterwards) and holds the whole state: per cell the number of real
 *      particles N, the centroid offset and the quasi-particles for the next step.
 *   3. The host adds particles (binned into lumps), hands its fluid velocity per cell, steps the
 *      simulation and reads fields (one value per cell) and scalars back.
 *
 * Rules that hold for every function:
 *   - Every function that can fail returns an ::lpm_status; #LPM_OK is 0. Nothing aborts, exits,
 *     prints or throws across this boundary.
 *   - A call that fails changes nothing: the scene or simulation is exactly as before the call.
 *     lpm_last_error() then returns a human-readable message naming what was wrong.
 *   - Arrays are owned by the caller; the library copies what it keeps and never holds on to a
 *     caller's pointer after the call returns.
 *   - A scene is 2-D unless `lattice.nz` is set (then 3-D). Cell (i, j), 0 <= i < nx,
 *     0 <= j < ny, is array element i + nx*j (x fastest); in 3-D cell (i, j, k) is element
 *     i + nx*(j + ny*k). So a Fortran array u(nx, ny) or u(nx, ny, nz) passes as it is, and a
 *     NumPy array is (ny, nx) or (nz, ny, nx). Vector fields are one array per component.
 *   - Distinct simulations (and scenes) may be used from different threads at the same time;
 *     one object must not be used by two threads at once. Error messages are per thread.
 *   - Units are SI throughout.
 *
 * Model equations are documented in docs/model-choices.md and the other pages of docs/, and
 * cited in the sources by the paper's numbers.
 */
#ifndef LPM_LPM_H
#define LPM_LPM_H

#include <stddef.h>

#if defined(_WIN32) && !defined(LPM_STATIC)
#  if defined(LPM_BUILDING_LIBRARY)
#    define LPM_API __declspec(dllexport)
#  else
#    define LPM_API __declspec(dllimport)
#  endif
#elif defined(__GNUC__) || defined(__clang__)
#  define LPM_API __attribute__((visibility("default")))
#else
#  define LPM_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------------
 * Version
 * ------------------------------------------------------------------------------------------- */

/** @name Version
 *  The version of this header; lpm_version_string() gives the library's. @{ */
/** Major version: a change breaks the ABI (and the SONAME, liblpm.so.MAJOR). */
#define LPM_VERSION_MAJOR 0
/** Minor version: additions only. */
#define LPM_VERSION_MINOR 1
/** Patch version: fixes only. */
#define LPM_VERSION_PATCH 0
/** Compile-time check: `LPM_VERSION_GE(0, 1, 0)` is true when this header is 0.1.0 or newer. */
#define LPM_VERSION_GE(major, minor, patch)                                                     \
    ((LPM_VERSION_MAJOR > (major)) ||                                                           \
     (LPM_VERSION_MAJOR == (major) && LPM_VERSION_MINOR > (minor)) ||                           \
     (LPM_VERSION_MAJOR == (major) && LPM_VERSION_MINOR == (minor) &&                           \
      LPM_VERSION_PATCH >= (patch)))
/** @} */

/** The version of the library linked at run time, e.g. "0.1.0".
 *  @return a static string, never NULL. */
LPM_API const char *lpm_version_string(void);

/* ---------------------------------------------------------------------------------------------
 * Status codes
 * ------------------------------------------------------------------------------------------- */

/** What a call returns. Values are fixed forever; new codes are only ever appended. After every
 *  failing call the object passed in is unchanged, and lpm_last_error() says what was wrong. */
typedef enum lpm_status {
    LPM_OK = 0,                      /**< success */
    LPM_ERROR_NULL_ARGUMENT = 1,     /**< a handle, name, value or array pointer was NULL */
    LPM_ERROR_INVALID_VALUE = 2,     /**< NaN/Inf, out of range, not an allowed choice, not integral */
    LPM_ERROR_UNKNOWN_NAME = 3,      /**< no parameter, field or scalar of that name (the message names the closest known one, if one is close) */
    LPM_ERROR_PARSE = 4,             /**< a scene file or value text that does not parse */
    LPM_ERROR_MISSING_PARAMETER = 5, /**< a required scene parameter was never set */
    LPM_ERROR_INCOMPATIBLE = 6,      /**< a combination of parameters that the model rules out */
    LPM_ERROR_UNSTABLE = 7,          /**< the time step is beyond the integrator's stability limit */
    LPM_ERROR_SIZE_MISMATCH = 8,     /**< an array length (ncells) that is not the lattice's */
    LPM_ERROR_OUTSIDE_LATTICE = 9,   /**< a particle position outside the lattice or in a solid cell */
    LPM_ERROR_NUMERICAL = 10,        /**< a NaN or Inf arose inside a step (the step was rolled back) */
    LPM_ERROR_IO = 11,               /**< a file could not be opened, read or written */
    LPM_ERROR_OUT_OF_MEMORY = 12,    /**< an allocation failed */
    LPM_ERROR_CORRUPT = 13,          /**< a checkpoint buffer that is truncated or fails its checksum */
    LPM_ERROR_VERSION = 14,          /**< a checkpoint written by an incompatible format version */
    LPM_ERROR_UNSUPPORTED = 15,      /**< a valid request this build does not implement (yet) */
    LPM_ERROR_INTERNAL = 16          /**< a bug in the library: please report it */
} lpm_status;

/** The enumerator's name without the prefix.
 *  @param status any value
 *  @return e.g. "ERROR_UNSTABLE"; "UNKNOWN_STATUS" for a value that is no ::lpm_status. Never NULL. */
LPM_API const char *lpm_status_name(lpm_status status);

/** The message of the last failing call on the calling thread.
 *  @return the message ("" if no call failed yet), valid until the next failing call on the same
 *  thread. Never NULL. */
LPM_API const char *lpm_last_error(void);

/* ---------------------------------------------------------------------------------------------
 * Scenes
 * ------------------------------------------------------------------------------------------- */

/** A scene: the parameters of a simulation, by name. Opaque; made by lpm_scene_create(). */
typedef struct lpm_scene lpm_scene;

/** Creates an empty scene (every parameter at its default, required ones unset).
 *  @param[out] scene receives the new scene
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_OUT_OF_MEMORY */
LPM_API lpm_status lpm_scene_create(lpm_scene **scene);

/** Destroys a scene.
 *  @param scene the scene, or NULL (nothing happens) */
LPM_API void lpm_scene_destroy(lpm_scene *scene);

/** Sets one parameter from text, e.g. ("drag", "stokes") or ("time.dt", "0.5"). Numbers are
 *  parsed in the C locale; an integer parameter takes only an integral value.
 *  @param scene the scene
 *  @param name  a parameter name (docs/parameters.md)
 *  @param value its value as text
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_UNKNOWN_NAME, #LPM_ERROR_PARSE (text that
 *  does not parse), #LPM_ERROR_INVALID_VALUE (out of range, not finite, not integral, no such
 *  choice) */
LPM_API lpm_status lpm_scene_set(lpm_scene *scene, const char *name, const char *value);

/** Sets one numeric parameter. A choice parameter (e.g. "drag") is refused here.
 *  @param scene the scene
 *  @param name  a numeric parameter's name
 *  @param value its value
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_UNKNOWN_NAME, #LPM_ERROR_INVALID_VALUE */
LPM_API lpm_status lpm_scene_set_real(lpm_scene *scene, const char *name, double value);

/** Reads one parameter as text. A parameter that was never set and has no default reads as "".
 *  @param scene    the scene
 *  @param name     a parameter name
 *  @param[out] buffer   receives the text and its NUL
 *  @param capacity the buffer's size in bytes (NUL included)
 *  @param[out] length   receives the text's length (without the NUL); may be NULL
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_UNKNOWN_NAME, #LPM_ERROR_SIZE_MISMATCH
 *  when the buffer is too small (nothing written) */
LPM_API lpm_status lpm_scene_get(const lpm_scene *scene, const char *name, char *buffer,
                                 size_t capacity, size_t *length);

/** Reads "name = value" lines from a text file; '#' starts a comment, blank lines are ignored.
 *  Either every line is applied or none is: on any error (with its line number in the message)
 *  the scene is unchanged.
 *  @param scene the scene
 *  @param path  the file
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_IO, #LPM_ERROR_PARSE,
 *  #LPM_ERROR_UNKNOWN_NAME, #LPM_ERROR_INVALID_VALUE */
LPM_API lpm_status lpm_scene_load(lpm_scene *scene, const char *path);

/** The number of scene parameters the library knows; their index runs from 0 to this - 1, in
 *  the order of docs/parameters.md (which is generated from this list).
 *  @return the number of parameters (0 only if memory ran out while the library built its table) */
LPM_API size_t lpm_scene_parameter_count(void);

/** Describes one scene parameter. Every string is static, owned by the library and valid for
 *  as long as it is loaded; each out-pointer may be NULL (that item is not returned). On
 *  failure nothing is written.
 *  @param index the parameter, 0 <= index < lpm_scene_parameter_count()
 *  @param[out] name receives its name, e.g. "time.dt"
 *  @param[out] kind receives "real", "integer" (a number that must be integral) or "choice"
 *  @param[out] default_value receives its default as the canonical text lpm_scene_get() reads
 *              from a new scene, e.g. "1000" or "off"; "" for a parameter without a default
 *              (one that must be set, or one the model needs only in some scenes, such as
 *              "drag.tau")
 *  @param[out] allowed receives the values it takes: for a choice its choices separated by '|',
 *              the default first (e.g. "off|on"); for a number its range, as "> 0", ">= 0",
 *              "[0, 1]", "(0, 1]" or "finite". Combinations of parameters are checked by
 *              lpm_sim_create().
 *  @param[out] description receives what it means, with its unit, e.g. "time step, s"
 *  @return #LPM_OK; #LPM_ERROR_INVALID_VALUE for an index out of range,
 *  #LPM_ERROR_OUT_OF_MEMORY */
LPM_API lpm_status lpm_scene_parameter_info(size_t index, const char **name, const char **kind,
                                            const char **default_value, const char **allowed,
                                            const char **description);

/* ---------------------------------------------------------------------------------------------
 * Simulations
 * ------------------------------------------------------------------------------------------- */

/** A simulation: the lattice and its whole state. Opaque; made by lpm_sim_create() or
 *  lpm_sim_load(). */
typedef struct lpm_sim lpm_sim;

/** Creates a simulation from a scene (copied).
 *  @param scene the scene
 *  @param[out] sim receives the new simulation
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_MISSING_PARAMETER (a required parameter
 *  unset), #LPM_ERROR_INCOMPATIBLE (a combination the model rules out), #LPM_ERROR_UNSTABLE
 *  (`euler` with constant tau_p and dt > 2 tau_p), #LPM_ERROR_OUT_OF_MEMORY */
LPM_API lpm_status lpm_sim_create(const lpm_scene *scene, lpm_sim **sim);

/** Destroys a simulation. Its smaller per-cell arrays' memory (up to 64 MiB in all) is kept,
 *  zeroed, for the next simulation of the process (docs/memory.md).
 *  @param sim the simulation, or NULL (nothing happens) */
LPM_API void lpm_sim_destroy(lpm_sim *sim);

/** Bins discrete particles into lumps: particle p at (x[p], y[p]) with velocity (vx[p], vy[p])
 *  becomes one piece of N = 1 in the cell that contains it, and every cell that receives
 *  particles is recombined with what it already holds (in input order). A position outside the
 *  lattice or in a solid cell, or any non-finite value, fails the whole call: nothing is added.
 *  @param sim   the simulation
 *  @param count the number of particles; 0 is a no-op (the arrays may then be NULL)
 *  @param x, y  positions, m (count values each)
 *  @param z     positions along z, m: required on a 3-D lattice, must be NULL on a 2-D one
 *  @param vx, vy velocities, m/s
 *  @param vz    velocities along z: required on a 3-D lattice, must be NULL on a 2-D one
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_INVALID_VALUE, #LPM_ERROR_OUTSIDE_LATTICE,
 *  #LPM_ERROR_NUMERICAL (velocities too large to square) */
LPM_API lpm_status lpm_sim_add_particles(lpm_sim *sim, size_t count, const double *x,
                                         const double *y, const double *z, const double *vx,
                                         const double *vy, const double *vz);

/** lpm_sim_add_particles() with statistical weights: parcel p stands for weight[p] > 0 real
 *  particles (any finite positive number, e.g. 1e-12 or 1e12), so N per cell is the sum of its
 *  parcels' weights.
 *  @param sim    the simulation
 *  @param count  the number of parcels
 *  @param x, y, z positions (z required on a 3-D lattice, NULL on a 2-D one)
 *  @param vx, vy, vz velocities (vz required on a 3-D lattice, NULL on a 2-D one)
 *  @param weight real particles per parcel; NULL means 1 each
 *  @return as lpm_sim_add_particles(); #LPM_ERROR_INVALID_VALUE for a weight that is not finite
 *  and > 0 */
LPM_API lpm_status lpm_sim_add_parcels(lpm_sim *sim, size_t count, const double *x, const double *y,
                                       const double *z, const double *vx, const double *vy,
                                       const double *vz, const double *weight);

/** Sets the fluid velocity of every cell, kept until changed. It starts at 0 everywhere.
 *  @param sim    the simulation
 *  @param ncells the number of cells, nx*ny (nx*ny*nz in 3-D)
 *  @param ux, uy the components, m/s (ncells values each)
 *  @param uz     required on a 3-D lattice, NULL on a 2-D one
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_SIZE_MISMATCH, #LPM_ERROR_INVALID_VALUE */
LPM_API lpm_status lpm_sim_set_fluid_velocity(lpm_sim *sim, size_t ncells, const double *ux,
                                              const double *uy, const double *uz);

/** Sets a host-given field.
 *  @param sim    the simulation
 *  @param field  "solid" (1 = solid cell, 0 = fluid; a cell that holds particles cannot be made
 *                solid), "fluid_velocity_x", "fluid_velocity_y" or (3-D) "fluid_velocity_z"
 *  @param ncells the number of cells, nx*ny (nx*ny*nz in 3-D)
 *  @param values ncells values
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_UNKNOWN_NAME, #LPM_ERROR_SIZE_MISMATCH,
 *  #LPM_ERROR_INVALID_VALUE */
LPM_API lpm_status lpm_sim_set_field(lpm_sim *sim, const char *field, size_t ncells,
                                     const double *values);

/** Advances the simulation. If any step fails, the state is rolled back to before the call.
 *  @param sim    the simulation
 *  @param nsteps the number of steps, >= 0
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_INVALID_VALUE, #LPM_ERROR_UNSTABLE (an
 *  `euler` step beyond 2 tau_p), #LPM_ERROR_NUMERICAL (a NaN or Inf arose) */
LPM_API lpm_status lpm_sim_step(lpm_sim *sim, int nsteps);

/** Copies one field into `out`. Empty cells read 0 in every field.
 *  @param sim    the simulation
 *  @param field  count, volume_fraction, velocity_x, velocity_y, mean_velocity_x,
 *                mean_velocity_y, offset_x, offset_y, sigma_x, sigma_y, granular_temperature,
 *                drag_work, collision_work, collision_count (N_c, the colliding particles of the
 *                last step), collision_work_excess (J, >= 0: how far |collision_work| exceeds the
 *                kinetic energy the cell held before its collisions; nonzero only under
 *                collision_work.accounting = estimate), fluid_force_x, fluid_force_y,
 *                kinetic_energy, solid, fluid_velocity_x or fluid_velocity_y; in 3-D also
 *                velocity_z, mean_velocity_z, offset_z, sigma_z, fluid_force_z and
 *                fluid_velocity_z (in 2-D the _z names are unknown). volume_fraction is the
 *                area fraction N pi d^2 / (4 dx dy) in 2-D, N pi d^3 / (6 dx dy dz) in 3-D
 *  @param ncells the number of cells, nx*ny (nx*ny*nz in 3-D)
 *  @param[out] out receives ncells values
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_UNKNOWN_NAME, #LPM_ERROR_SIZE_MISMATCH */
LPM_API lpm_status lpm_sim_get_field(const lpm_sim *sim, const char *field, size_t ncells,
                                     double *out);

/** Reads one scalar.
 *  @param sim  the simulation
 *  @param name time, steps, particles (in the lattice: particles_added - particles_out, kept
 *              as a ledger, so whole particles read back whole; the count field sums to it
 *              within round-off), particles_added, particles_out (and per side
 *              particles_out_xlo, _xhi, _ylo, _yhi; in 3-D _zlo, _zhi), kinetic_energy,
 *              momentum_x, momentum_y (in 3-D momentum_z), collision_work_total,
 *              drag_work_total, nx, ny (in 3-D nz) or ncells
 *  @param[out] value receives the value
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_UNKNOWN_NAME */
LPM_API lpm_status lpm_sim_get_real(const lpm_sim *sim, const char *name, double *value);

/** The box of the global lattice this simulation holds: cells lo[a] <= index < hi[a] on each
 *  axis (the third entries are 0 and 1 in 2-D). A serial simulation holds the whole lattice;
 *  one made by lpm_sim_create_mpi() (lpm/lpm_mpi.h) holds its rank's box, and its fields and
 *  `ncells` are that box's.
 *  @param sim the simulation
 *  @param[out] lo receives the first cell of the box on each axis (3 entries)
 *  @param[out] hi receives one past the last cell on each axis (3 entries)
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT */
LPM_API lpm_status lpm_sim_get_box(const lpm_sim *sim, long lo[3], long hi[3]);

/* ---------------------------------------------------------------------------------------------
 * Checkpoints: the scene and the whole state, in a versioned, self-describing format with a
 * checksum (docs/checkpoint.md). A simulation loaded from a checkpoint continues exactly as the
 * saved one would.
 * ------------------------------------------------------------------------------------------- */

/** Writes the checkpoint into a caller buffer.
 *  @param sim      the simulation
 *  @param[out] buffer receives the checkpoint; NULL asks for the size only
 *  @param capacity the buffer's size in bytes
 *  @param[out] size receives the checkpoint's length in bytes
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_SIZE_MISMATCH when capacity is too small */
LPM_API lpm_status lpm_sim_save(const lpm_sim *sim, void *buffer, size_t capacity, size_t *size);

/** Creates a new simulation from a checkpoint.
 *  @param buffer the checkpoint
 *  @param size   its length in bytes
 *  @param[out] sim receives the simulation, only on success
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_CORRUPT (truncated or damaged data),
 *  #LPM_ERROR_VERSION (another format version or byte order) */
LPM_API lpm_status lpm_sim_load(const void *buffer, size_t size, lpm_sim **sim);

/** lpm_sim_save() into a file. Saving is atomic: the checkpoint is written to a temporary file
 *  in the same directory, flushed to disk and renamed over `path`, so a crash never leaves a
 *  partial file where the previous checkpoint was.
 *  @param sim  the simulation
 *  @param path the file
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_IO */
LPM_API lpm_status lpm_sim_save_file(const lpm_sim *sim, const char *path);
/** lpm_sim_load() from a file.
 *  @param path the file
 *  @param[out] sim receives the simulation, only on success
 *  @return as lpm_sim_load(); #LPM_ERROR_IO when the file cannot be read */
LPM_API lpm_status lpm_sim_load_file(const char *path, lpm_sim **sim);

#ifdef __cplusplus
}
#endif

#endif /* LPM_LPM_H */
