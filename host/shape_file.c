/* The files a part shape comes from (shape_file.h): a height field's grid as CSV (the
 * strict host reader, csv.h) and a triangle mesh as ASCII or binary STL (ADMesh), both
 * copied into the scene's pool after every value is checked. */
#include "shape_file.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <admesh/stl.h>

#include "csv.h"
#include "err_msg.h"
#include "input_file.h"

int sim_shape_load_heightfield(sim_scene *s, sim_body *b, const char *path, char *err,
                               size_t errlen)
{
    static csv_reader r;
    double *H = &s->pool.hf[s->pool.hf_used];
    const int room = SIM_HF_MAX - s->pool.hf_used;
    int nx = 0, ny = 0, used = 0;
    FILE *fp = input_file_open(path, "r", err, errlen);
    if (!fp) return -1;
    csv_reader_init(&r, fp);
    for (;;) {
        csv_result cr = csv_next(&r);
        int i;
        if (cr == CSV_EOF) break;
        if (cr != CSV_OK) {
            host_msg(err, errlen, "%s:%ld: %s", path, r.line, csv_result_str(cr));
            (void)fclose(fp); /* a read stream: closing loses nothing */
            return -1;
        }
        if (r.n == 1 && r.cell[0][0] == 0) continue; /* a blank line */
        if (ny == 0) nx = r.n;
        if (r.n != nx) {
            host_msg(err, errlen, "%s:%ld: %d heights, the first row has %d", path, r.line, r.n,
                     nx);
            (void)fclose(fp);
            return -1;
        }
        if (used + nx > room) {
            host_msg(err, errlen, "%s:%ld: more than the %d heights the scene holds", path, r.line,
                     room);
            (void)fclose(fp);
            return -1;
        }
        for (i = 0; i < nx; ++i) {
            double h;
            csv_num_result nr = csv_parse_double(r.cell[i], &h);
            if (nr != CSV_NUM_OK || fabs(h) > SIM_SHAPE_HEIGHT_MAX) {
                host_msg(err, errlen, "%s:%ld: cell %d: %s", path, r.line, i + 1,
                         nr != CSV_NUM_OK ? csv_num_result_str(nr) : "a height beyond 2 m");
                (void)fclose(fp);
                return -1;
            }
            H[used++] = h;
        }
        ++ny;
    }
    (void)fclose(fp);
    if (nx < 2 || ny < 2) {
        host_msg(err, errlen, "%s: %d x %d heights; a height field needs at least 2 x 2", path, nx,
                 ny);
        return -1;
    }
    b->hf_off = s->pool.hf_used;
    b->hf_nx = nx;
    b->hf_ny = ny;
    s->pool.hf_used += used;
    return 0;
}

int sim_shape_load_stl(sim_scene *s, sim_body *b, const char *path, double scale, char *err,
                       size_t errlen)
{
    static stl_file stl;
    char name[1024];
    int k, i, j, n, room = SIM_MESH_MAX - s->pool.mesh_used;
    if (strlen(path) >= sizeof name) {
        host_msg(err, errlen, "%s: path too long", path);
        return -1;
    }
    /* ADMesh reports an unreadable file on stderr only, and opens whatever it is
     * given: say it ourselves first */
    if (input_file_check(path, err, errlen) != 0) return -1;
    memcpy(name, path, strlen(path) + 1);
    memset(&stl, 0, sizeof stl);
    stl_open(&stl, name);
    if (stl.error) {
        stl_close(&stl);
        host_msg(err, errlen, "%s: not a readable STL file (ADMesh)", path);
        return -1;
    }
    n = stl.stats.number_of_facets;
    if (n < 1 || n > room) {
        stl_close(&stl);
        host_msg(err, errlen, "%s: %d triangles; the scene holds 1 to %d more", path, n, room);
        return -1;
    }
    for (k = 0; k < n; ++k) {
        const stl_facet *f = &stl.facet_start[k];
        for (i = 0; i < 3; ++i) {
            const double v[3] = {f->vertex[i].x, f->vertex[i].y, f->vertex[i].z};
            for (j = 0; j < 3; ++j) {
                double x = scale * v[j];
                if (!isfinite(x) || fabs(x) > SIM_SHAPE_HEIGHT_MAX) {
                    stl_close(&stl);
                    host_msg(err, errlen,
                             "%s: triangle %d, vertex %d: a coordinate beyond 2 m (or not "
                             "finite) once scaled by %g", path, k + 1, i + 1, scale);
                    return -1;
                }
                s->pool.tri[s->pool.mesh_used + k][i][j] = x;
            }
        }
    }
    stl_close(&stl);
    b->mesh_off = s->pool.mesh_used;
    b->mesh_n = n;
    s->pool.mesh_used += n;
    return 0;
}
