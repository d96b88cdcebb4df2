#include "vti.h"

#include <stdio.h>

int write_vti(const char *path, int nx, int ny, int nz, const double spacing[3], const double origin[3],
              const char *const *names, const double *const *fields, int count) {
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    const long cells = (long)nx * ny * (nz > 0 ? nz : 1);
    fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
               "  <ImageData WholeExtent=\"0 %d 0 %d 0 %d\" Origin=\"%g %g %g\" Spacing=\"%g %g %g\">\n"
               "    <Piece Extent=\"0 %d 0 %d 0 %d\">\n      <CellData Scalars=\"%s\">\n",
            nx, ny, nz, origin[0], origin[1], origin[2], spacing[0], spacing[1], spacing[2], nx, ny, nz, names[0]);
    for (int k = 0; k < count; ++k) {
        fprintf(f, "        <DataArray type=\"Float64\" Name=\"%s\" format=\"ascii\">\n", names[k]);
        for (long c = 0; c < cells; ++c) fprintf(f, "%.9g%c", fields[k][c], (c + 1) % nx ? ' ' : '\n');
        fprintf(f, "        </DataArray>\n");
    }
    fprintf(f, "      </CellData>\n    </Piece>\n  </ImageData>\n</VTKFile>\n");
    const int failed = ferror(f);
    return fclose(f) != 0 || failed ? -1 : 0;
}
