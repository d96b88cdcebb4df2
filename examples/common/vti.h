/* Cell fields as VTK ImageData XML files (.vti, ASCII), which ParaView opens: one DataArray of
 * CellData per field, cell (i, j, k) at element i + nx*(j + ny*k) as the library writes them. */
#ifndef LPM_EXAMPLES_VTI_H
#define LPM_EXAMPLES_VTI_H

/* Writes `count` fields named `names` over nx*ny*nz cells of size spacing[] from origin[]; nz = 0
 * for a 2-D lattice (a flat image of nx*ny cells). Returns 0, or -1 when the file could not be
 * written (errno says why). */
int write_vti(const char *path, int nx, int ny, int nz, const double spacing[3], const double origin[3],
              const char *const *names, const double *const *fields, int count);

#endif
