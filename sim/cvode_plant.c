/* The paper's plant on SUNDIALS CVODE: joints as double integrators behind a first-order
 * velocity-servo lag plus a smooth disturbance, and compliant contact of the cylindrical
 * tool with the target and obstacles: boxes, cylinders and spheres through libccd (MPR),
 * the other part shapes through host/shape.h. docs/sim-cvode.md gives the equations, the
 * tolerances and why, and the measured figures. */
#include "cvode_plant.h"
#include "cvode_nvector.h"
#include "cvode_servo_ls.h"
#include "shape.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ccd/ccd.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_dense.h>

#define CV_PI 3.14159265358979323846

/* BDF tolerances. What matters is absolute: 1e-9 rad of joint angle is about 1e-9 m
 * at the TCP (under 1 m of reach), 1e-5 N on a 10 kN/m contact; the relative part is
 * kept small because |q| is a few rad and would otherwise dominate the weight. */
#define CV_RTOL 1e-8
#define CV_ATOL_Q 1e-9    /* rad */
#define CV_ATOL_QD 1e-8   /* rad/s */
/* First step after a restart, as a fraction of the plant step: CVODE's own estimate is
 * cautious for these tolerances; a quarter step passes the error test and cuts the
 * steps by a third when the command changes every plant step (3.1 vs 4.7 per ms). */
#define CV_H0_FRAC 0.25
/* A step that meets more events than this is a chattering contact, not physics. */
#define CV_MAX_ROOTS_PER_STEP 100
/* Where no face normal separates the bodies (near an edge or a corner) the separation
 * comes from libccd on the tool grown by this margin, up to the margin. */
#define CV_SEP_MARGIN 0.010   /* m */
/* The smallest separation reported while libccd says "apart": keeps the sign right. */
#define CV_SEP_FLOOR 1e-15    /* m */
/* MPR stops when a new support point gains less than this along the portal normal;
 * 0.1 nm is far below anything the forces resolve (1e-6 N at 10 kN/m). */
#define CV_MPR_TOL 1e-10      /* m */
#define CV_MPR_MAX_IT 200UL
/* The face model applies while the tool axis is within 45 degrees of the surface
 * normal; beyond that the rim or the side touches and a point contact is the model. */
#define CV_FACE_COS 0.70710678118654752

/* A box in the base frame; inner is the interior point handed to MPR as its centre. */
typedef struct {
    double c[3];
    double R[3][3];
    double e[3];          /* half extents */
    double inner[3];
} box_geo;

/* The tool: a cylinder of radius r and half length h about centre c along unit axis a,
 * optionally grown by margin in every direction (a rounded cylinder). */
typedef struct {
    double c[3];
    double a[3];
    double r, h, margin;
} cyl_geo;

/* The contact geometry of one body (collide). */
typedef struct {
    int touching;
    int from_ccd;       /* the normal and point are libccd's */
    double g;           /* root function value */
    double depth;
    double n[3];        /* out of the body, towards the tool */
    double pos[3];
    int face_plane;     /* a part shape's face contact: against the tangent plane n.x = plane_h */
    double plane_h;
} collision;

typedef struct {
    sim_scene scene;
    hpfc_chain chain;
    int n, nb;
    double t;
    double cmd[HPFC_MAX_DOF];
    int seg_present[SIM_CVODE_MAX_BODIES];  /* presence frozen over a segment */
    int in_contact[SIM_CVODE_MAX_BODIES];   /* sign of the root function */
    int need_reinit;
    double maxstep;
    /* A body without keyframes never moves (host/scene.c: its offset is zero whatever t),
     * so its pose is taken once from sim_body_pose at creation: the same values. */
    int still[SIM_CVODE_MAX_BODIES];
    hpfc_pose still_pose[SIM_CVODE_MAX_BODIES];
    /* The last root evaluation's geometry, keyed on its time and tool pose: read() at the
     * end of a step almost always asks for the same state, and the geometry is a function
     * of just these, so it is reused when both are equal to the bit. */
    double memo_t;
    hpfc_pose memo_tcp;
    int memo_ok[SIM_CVODE_MAX_BODIES];
    box_geo memo_bx[SIM_CVODE_MAX_BODIES];
    double memo_tw[SIM_CVODE_MAX_BODIES][6];
    collision memo_col[SIM_CVODE_MAX_BODIES];
    ccd_t ccd;
    ccd_t ccd_convex;   /* a cylinder or sphere part (a cyl_geo) against the tool */
    SUNContext ctx;
    N_Vector y, atol;
    SUNMatrix A;
    SUNLinearSolver LS;
    void *mem;
    int rootsfound[SIM_CVODE_MAX_BODIES];
    sim_cvode_info info;
    char cv_msg[200];
} cv_impl;

/* ---- small vector helpers ---- */

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double c[3])
{
    double r0 = a[1] * b[2] - a[2] * b[1];
    double r1 = a[2] * b[0] - a[0] * b[2];
    double r2 = a[0] * b[1] - a[1] * b[0];
    c[0] = r0;
    c[1] = r1;
    c[2] = r2;
}

static double norm3(const double a[3])
{
    return sqrt(dot3(a, a));
}

/* ---- disturbance ---- */

double sim_plant_cvode_dist_phase(int joint)
{
    /* the golden angle: no two joints share a phase, so no joint pair moves in step */
    return (double)joint * 2.39996322972865332;
}

double sim_plant_cvode_disturbance(const sim_scene *s, int joint, double t)
{
    if (s->dist_amp == 0.0) return 0.0;
    return s->dist_amp * sin(2.0 * CV_PI * s->dist_freq * t + sim_plant_cvode_dist_phase(joint));
}

/* ---- libccd shapes ---- */

static void box_support(const void *obj, const ccd_vec3_t *dir, ccd_vec3_t *v)
{
    const box_geo *b = (const box_geo *)obj;
    double s[3];
    int i;
    for (i = 0; i < 3; ++i) {
        /* local direction component along box axis i */
        double dl = b->R[0][i] * dir->v[0] + b->R[1][i] * dir->v[1] + b->R[2][i] * dir->v[2];
        s[i] = dl >= 0.0 ? b->e[i] : -b->e[i];
    }
    for (i = 0; i < 3; ++i)
        v->v[i] = b->c[i] + b->R[i][0] * s[0] + b->R[i][1] * s[1] + b->R[i][2] * s[2];
}

static void box_center(const void *obj, ccd_vec3_t *v)
{
    const box_geo *b = (const box_geo *)obj;
    v->v[0] = b->inner[0];
    v->v[1] = b->inner[1];
    v->v[2] = b->inner[2];
}

static void cyl_support(const void *obj, const ccd_vec3_t *dir, ccd_vec3_t *v)
{
    const cyl_geo *c = (const cyl_geo *)obj;
    double d[3], da, p[3], np, nd, ax;
    int i;
    for (i = 0; i < 3; ++i) d[i] = dir->v[i];
    da = dot3(d, c->a);
    for (i = 0; i < 3; ++i) p[i] = d[i] - da * c->a[i];
    np = norm3(p);
    nd = norm3(d);
    ax = da >= 0.0 ? c->h : -c->h;
    for (i = 0; i < 3; ++i) {
        double x = c->c[i] + ax * c->a[i];
        if (np > 1e-300) x += c->r * p[i] / np;
        if (c->margin > 0.0 && nd > 1e-300) x += c->margin * d[i] / nd;
        v->v[i] = x;
    }
}

static void cyl_center(const void *obj, ccd_vec3_t *v)
{
    const cyl_geo *c = (const cyl_geo *)obj;
    v->v[0] = c->c[0];
    v->v[1] = c->c[1];
    v->v[2] = c->c[2];
}

/* ---- geometry of the tool and the bodies ---- */

static void tool_geo(const cv_impl *m, const hpfc_pose *tcp, cyl_geo *cy)
{
    int i;
    cy->r = m->scene.tool_radius;
    cy->h = 0.5 * m->scene.tool_length;
    cy->margin = 0.0;
    for (i = 0; i < 3; ++i) {
        cy->a[i] = tcp->R[i][2];
        /* the TCP is the free face centre; the cylinder extends back towards the flange */
        cy->c[i] = tcp->p[i] - cy->h * cy->a[i];
    }
}

static const sim_body *body_of(const cv_impl *m, int j)
{
    return j == 0 ? &m->scene.target : &m->scene.obst[j - 1];
}

/* The box of body j at t, and an interior point near the tool for MPR: starting the
 * portal search from under the tool makes the ray to the tool leave the box near the
 * contact rather than through whichever face the box centre happens to favour. */
static void body_geo(const cv_impl *m, int j, double t, const cyl_geo *cy, box_geo *bx,
                     double twist[6])
{
    const sim_body *b = body_of(m, j);
    hpfc_pose T;
    double l[3];
    int i;
    if (m->still[j]) {
        T = m->still_pose[j];
        for (i = 0; i < 6; ++i) twist[i] = 0.0;
    } else {
        sim_body_pose(b, t, &T, twist);
    }
    for (i = 0; i < 3; ++i) {
        bx->c[i] = T.p[i];
        bx->R[i][0] = T.R[i][0];
        bx->R[i][1] = T.R[i][1];
        bx->R[i][2] = T.R[i][2];
        bx->e[i] = 0.5 * b->size[i];
    }
    for (i = 0; i < 3; ++i) {
        double d = (cy->c[0] - bx->c[0]) * bx->R[0][i] + (cy->c[1] - bx->c[1]) * bx->R[1][i]
                   + (cy->c[2] - bx->c[2]) * bx->R[2][i];
        double lim = 0.5 * bx->e[i];
        l[i] = d > lim ? lim : (d < -lim ? -lim : d);
    }
    for (i = 0; i < 3; ++i)
        bx->inner[i] = bx->c[i] + bx->R[i][0] * l[0] + bx->R[i][1] * l[1] + bx->R[i][2] * l[2];
}

/* libccd's verdict, normal (unit) and contact position; its depth is not used: the
 * overlap along its normal is computed exactly by overlap_along. */
static int mpr(cv_impl *m, const box_geo *bx, const cyl_geo *cy, double n[3], double pos[3])
{
    double len;
    ccd_real_t dep = 0.0;
    ccd_vec3_t dir, ps;
    m->info.ccd_calls++;
    /* obj1 = box, obj2 = tool: dir is the way to move the tool out, i.e. the normal out
     * of the body towards the tool */
    if (ccdMPRPenetration(bx, cy, &m->ccd, &dep, &dir, &ps) != 0) return 0;
    len = sqrt(dir.v[0] * dir.v[0] + dir.v[1] * dir.v[1] + dir.v[2] * dir.v[2]);
    /* a touching contact comes back with depth 0 and no direction */
    if (!(len > 0.5)) len = 0.0;
    n[0] = len > 0.0 ? dir.v[0] / len : 0.0;
    n[1] = len > 0.0 ? dir.v[1] / len : 0.0;
    n[2] = len > 0.0 ? dir.v[2] / len : 0.0;
    pos[0] = ps.v[0];
    pos[1] = ps.v[1];
    pos[2] = ps.v[2];
    return 1;
}

/* Extent of the tool along unit u beyond its centre: h |a.u| + r sqrt(1 - (a.u)^2). */
static double cyl_extent(const cyl_geo *cy, const double u[3])
{
    double au = dot3(cy->a, u), s = 1.0 - au * au;
    return cy->h * fabs(au) + cy->r * sqrt(s > 0.0 ? s : 0.0) + cy->margin;
}

/* How far the tool must move along unit u to clear the box: max over the box of u.x
 * minus min over the tool of u.y. Negative: separated along u by that much. Any u gives
 * an upper bound on the penetration depth, and a lower bound on the distance when
 * negative. */
static double overlap_along(const box_geo *bx, const cyl_geo *cy, const double u[3])
{
    double hb = dot3(bx->c, u);
    int i;
    for (i = 0; i < 3; ++i) {
        double fu = bx->R[0][i] * u[0] + bx->R[1][i] * u[1] + bx->R[2][i] * u[2];
        hb += bx->e[i] * fabs(fu);
    }
    return hb - (dot3(cy->c, u) - cyl_extent(cy, u));
}

static int point_in_box(const box_geo *bx, const double p[3])
{
    int i;
    for (i = 0; i < 3; ++i) {
        double l = (p[0] - bx->c[0]) * bx->R[0][i] + (p[1] - bx->c[1]) * bx->R[1][i]
                   + (p[2] - bx->c[2]) * bx->R[2][i];
        if (fabs(l) > bx->e[i]) return 0;
    }
    return 1;
}

static int point_in_cyl(const cyl_geo *cy, const double p[3])
{
    double r[3], ax, rad2;
    int i;
    for (i = 0; i < 3; ++i) r[i] = p[i] - cy->c[i];
    ax = dot3(r, cy->a);
    rad2 = dot3(r, r) - ax * ax;
    return fabs(ax) <= cy->h && rad2 <= cy->r * cy->r;
}

static void support_of(ccd_support_fn f, const void *obj, const double u[3], double out[3])
{
    ccd_vec3_t d, v;
    d.v[0] = u[0];
    d.v[1] = u[1];
    d.v[2] = u[2];
    f(obj, &d, &v);
    out[0] = v.v[0];
    out[1] = v.v[1];
    out[2] = v.v[2];
}

/* 1 when the tool point y lies in the box at least depth - 1e-13 m from each of its face
 * planes. The ball of that radius about y is then in the box, so the Minkowski
 * difference box - tool holds the ball of that radius about the origin: overlap_along(u)
 * >= depth - 1e-13 m for every unit u (rounding adds under 1e-14 m). No direction,
 * libccd's included, can then beat the best face axis by the 1e-12 m an edge contact
 * needs in collide. */
static int deep_inside(const box_geo *bx, const double y[3], double depth)
{
    int i;
    if (!point_in_box(bx, y)) return 0;
    for (i = 0; i < 3; ++i) {
        double l = (y[0] - bx->c[0]) * bx->R[0][i] + (y[1] - bx->c[1]) * bx->R[1][i]
                   + (y[2] - bx->c[2]) * bx->R[2][i];
        if (bx->e[i] - fabs(l) < depth - 1e-13) return 0;
    }
    return 1;
}

/* Contact geometry of the tool with a box.
 * libccd's MPR is reliable on edges and corners but not when two flat faces are
 * parallel, the normal case of a tool face on a surface: there its portal collapses
 * onto a supporting plane that is not the face (measured: 13.3 mm for an exact 2.000 mm
 * flat-on-flat contact; EPA gave 2.22 mm). So every libccd answer is checked against
 * the separating-axis overlaps along the box's face normals and the tool axis, which
 * are exact for face contacts, and the smallest valid translation wins.
 * g is -depth while intersecting and the separation otherwise: continuous through 0
 * at touching for face contacts; elsewhere it may jump, but never across 0 except at
 * the change of the intersection verdict, where CVODE then locates the jump. */
static void collide(cv_impl *m, const box_geo *bx, const cyl_geo *cy, collision *res)
{
    double best = 1e300, ub[3] = {0, 0, 0}, u[3], o, dn[3], ps[3], yt[3], mu[3];
    int i, s, ccd_hit;
    memset(res, 0, sizeof *res);
    /* separating-axis candidates: +-box axes, +-tool axis */
    for (i = 0; i < 4; ++i) {
        for (s = -1; s <= 1; s += 2) {
            int k;
            for (k = 0; k < 3; ++k) u[k] = (double)s * (i < 3 ? bx->R[k][i] : cy->a[k]);
            o = overlap_along(bx, cy, u);
            if (o < best) {
                best = o;
                for (k = 0; k < 3; ++k) ub[k] = u[k];
            }
        }
    }
    if (best < 0.0) {
        /* apart along a face normal or the tool axis: that gap bounds the distance */
        res->g = -best;
        return;
    }
    for (i = 0; i < 3; ++i) mu[i] = -ub[i];
    support_of(cyl_support, cy, mu, yt);   /* deepest tool point into the box */
    if (deep_inside(bx, yt, best)) {
        /* the tool sits deep in the box (a face pressed into a face): libccd's answer
         * could not make an edge contact, and the witness yt says touching, so the
         * outcome is the one below with or without it; the query is skipped */
        ccd_hit = 0;
    } else {
        ccd_hit = mpr(m, bx, cy, dn, ps);
    }
    if (ccd_hit && norm3(dn) > 0.5) {
        double om = overlap_along(bx, cy, dn);
        if (om < best - 1e-12) {
            /* libccd's direction clears the tool sooner: an edge or corner contact */
            res->touching = 1;
            res->from_ccd = 1;
            res->depth = om;
            for (i = 0; i < 3; ++i) {
                res->n[i] = dn[i];
                res->pos[i] = ps[i];
            }
            res->g = -om;
            return;
        }
    }
    {
        double xb[3];
        support_of(box_support, bx, ub, xb);   /* deepest box point into the tool */
        if (ccd_hit || point_in_box(bx, yt) || point_in_cyl(cy, xb)) {
            res->touching = 1;
            res->depth = best;
            for (i = 0; i < 3; ++i) {
                res->n[i] = ub[i];
                /* midway through the overlap at the deepest tool point */
                res->pos[i] = yt[i] + 0.5 * best * ub[i];
            }
            res->g = -best;
            return;
        }
    }
    /* overlapping along every candidate axis yet apart: near an edge or a corner, where
     * libccd is reliable; measure the distance on the tool grown by the margin */
    {
        cyl_geo grown = *cy;
        grown.margin = CV_SEP_MARGIN;
        if (mpr(m, bx, &grown, dn, ps) && norm3(dn) > 0.5) {
            double gap = CV_SEP_MARGIN - overlap_along(bx, &grown, dn);
            res->g = gap > CV_SEP_FLOOR ? gap : CV_SEP_FLOOR;
        } else {
            res->g = CV_SEP_MARGIN;
        }
    }
}

/* ---- part shapes other than the box ---- */

/* A cylinder or sphere part as a cyl_geo (a sphere: a point grown by its radius), so
 * that libccd and the overlaps take it with the tool's own support function. */
static void convex_part(const sim_body *b, const box_geo *bx, cyl_geo *pt)
{
    int i;
    for (i = 0; i < 3; ++i) {
        pt->c[i] = bx->c[i];
        pt->a[i] = bx->R[i][0];
    }
    if (b->shape == SIM_SHAPE_SPHERE) {
        pt->r = pt->h = 0.0;
        pt->margin = b->radius;
    } else {
        pt->r = b->radius;
        pt->h = 0.5 * b->length;
        pt->margin = 0.0;
    }
}

/* How far the tool must move along unit u to clear the convex part (overlap_along's
 * counterpart): an upper bound on the depth, minus a lower bound on the distance. */
static double overlap_convex(const cyl_geo *pt, const cyl_geo *cy, const double u[3])
{
    return dot3(pt->c, u) + cyl_extent(pt, u) - (dot3(cy->c, u) - cyl_extent(cy, u));
}

static int mpr_convex(cv_impl *m, const cyl_geo *pt, const cyl_geo *cy, double n[3], double pos[3])
{
    double len;
    ccd_real_t dep = 0.0;
    ccd_vec3_t dir, ps;
    int i;
    m->info.ccd_calls++;
    if (ccdMPRPenetration(pt, cy, &m->ccd_convex, &dep, &dir, &ps) != 0) return 0;
    len = sqrt(dir.v[0] * dir.v[0] + dir.v[1] * dir.v[1] + dir.v[2] * dir.v[2]);
    if (!(len > 0.5)) len = 0.0;
    for (i = 0; i < 3; ++i) {
        n[i] = len > 0.0 ? dir.v[i] / len : 0.0;
        pos[i] = ps.v[i];
    }
    return 1;
}

/* The tool against a cylinder or sphere part away from the face model: the box's
 * procedure (collide) with the part's axis for the box's face normals: the smallest
 * candidate overlap, libccd's direction where it clears the tool sooner, the grown tool
 * for a lower bound on the distance when MPR says apart. */
static void collide_convex(cv_impl *m, const cyl_geo *pt, const cyl_geo *cy, collision *res)
{
    double best = 1e300, ub[3] = {0, 0, 0}, u[3], o, dn[3], ps[3], yt[3], mu[3];
    int i, s, k;
    for (i = 0; i < 2; ++i)
        for (s = -1; s <= 1; s += 2) {
            for (k = 0; k < 3; ++k) u[k] = (double)s * (i == 0 ? pt->a[k] : cy->a[k]);
            o = overlap_convex(pt, cy, u);
            if (o < best) {
                best = o;
                for (k = 0; k < 3; ++k) ub[k] = u[k];
            }
        }
    if (best < 0.0) {
        res->g = -best;
        return;
    }
    if (mpr_convex(m, pt, cy, dn, ps) && norm3(dn) > 0.5) {
        double om = overlap_convex(pt, cy, dn);
        res->touching = 1;
        if (om < best - 1e-12) {
            res->from_ccd = 1;
            res->depth = om;
            for (i = 0; i < 3; ++i) {
                res->n[i] = dn[i];
                res->pos[i] = ps[i];
            }
        } else {
            for (i = 0; i < 3; ++i) mu[i] = -ub[i];
            support_of(cyl_support, cy, mu, yt);
            res->depth = best;
            for (i = 0; i < 3; ++i) {
                res->n[i] = ub[i];
                res->pos[i] = yt[i] + 0.5 * best * ub[i];
            }
        }
        res->g = -res->depth;
        return;
    }
    {
        cyl_geo grown = *cy;
        grown.margin = CV_SEP_MARGIN;
        if (mpr_convex(m, pt, &grown, dn, ps) && norm3(dn) > 0.5) {
            double gap = CV_SEP_MARGIN - overlap_convex(pt, &grown, dn);
            res->g = gap > CV_SEP_FLOOR ? gap : CV_SEP_FLOOR;
        } else {
            res->g = CV_SEP_MARGIN;
        }
    }
}

/* Contact geometry of the tool with a part shape. Where the free face's centre lies over
 * the surface with the tool axis within 45 degrees of the normal there, the contact is
 * the face against the tangent plane at that foot: depth of the deepest face point,
 * g = -depth continuous through touching. Elsewhere libccd for the convex shapes, and the
 * deepest of the tool's surface samples (shape.h) for the bore, height field and mesh. */
static void collide_shape(cv_impl *m, const sim_body *b, const box_geo *bx, const cyl_geo *cy,
                          collision *res)
{
    hpfc_pose T;
    sim_surface sf;
    double f[3], na;
    int i, k;
    memset(res, 0, sizeof *res);
    for (i = 0; i < 3; ++i) {
        T.p[i] = bx->c[i];
        for (k = 0; k < 3; ++k) T.R[i][k] = bx->R[i][k];
        f[i] = cy->c[i] + cy->h * cy->a[i];
    }
    sim_shape_surface(&m->scene, b, &T, f, &sf);
    na = dot3(sf.n, cy->a);
    if (sf.over && -na >= CV_FACE_COS) {
        double s2 = 1.0 - na * na, s = sqrt(s2 > 0.0 ? s2 : 0.0), depth = -sf.dist + cy->r * s;
        res->face_plane = 1;
        res->plane_h = dot3(sf.n, sf.foot);
        res->g = -depth;
        for (i = 0; i < 3; ++i) res->n[i] = sf.n[i];
        if (depth > 0.0) {
            res->touching = 1;
            res->depth = depth;
            for (i = 0; i < 3; ++i) {
                /* the rim point deepest below the plane, moved half way through */
                double ey = s > 1e-12 ? -(sf.n[i] - na * cy->a[i]) / s : 0.0;
                res->pos[i] = f[i] + cy->r * ey + 0.5 * depth * sf.n[i];
            }
        }
        return;
    }
    if (b->shape == SIM_SHAPE_SPHERE || b->shape == SIM_SHAPE_CYLINDER) {
        cyl_geo pt;
        convex_part(b, bx, &pt);
        collide_convex(m, &pt, cy, res);
        return;
    }
    {
        double dep, n[3], pt[3];
        if (sim_shape_tool_deepest(&m->scene, b, &T, cy->c, cy->a, cy->r, 2.0 * cy->h, &dep, n,
                                   pt)) {
            res->touching = 1;
            res->depth = dep;
            for (i = 0; i < 3; ++i) {
                res->n[i] = n[i];
                res->pos[i] = pt[i];
            }
            res->g = -dep;
        } else {
            /* the nearest sample's distance; no sample over the surface: far */
            res->g = dep < -1e299 ? CV_SEP_MARGIN : (-dep > CV_SEP_FLOOR ? -dep : CV_SEP_FLOOR);
        }
    }
}

/* The contact geometry of body j, whatever its shape (boxes: collide, unchanged). */
static void collide_body(cv_impl *m, int j, const box_geo *bx, const cyl_geo *cy, collision *res)
{
    const sim_body *b = body_of(m, j);
    if (b->shape == SIM_SHAPE_BOX) collide(m, bx, cy, res);
    else collide_shape(m, b, bx, cy, res);
}

/* ---- the face model: an elastic bed under the tool's face disc ----
 * The depth over the face is linear, delta(y) = delta_c + s y (y along the steepest
 * direction in the face, s = sin tilt). Over the part of the disc where it is positive,
 * a circular segment y >= ya, these are the area, first and second moments in y and the
 * second moment in x, closed form with ya = r cos(alpha). */
typedef struct {
    double A, S1, S2, Ix;
} seg_moments;

static void segment_moments(double delta_c, double s, double r, seg_moments *g)
{
    double alpha, sa, ca;
    if (s * r <= 1e-15 * (fabs(delta_c) + 1e-300)) {
        alpha = delta_c > 0.0 ? CV_PI : 0.0;
    } else {
        double ya = -delta_c / s;
        if (ya <= -r) alpha = CV_PI;
        else if (ya >= r) alpha = 0.0;
        else alpha = acos(ya / r);
    }
    sa = sin(alpha);
    ca = cos(alpha);
    g->A = r * r * (alpha - sa * ca);
    g->S1 = (2.0 / 3.0) * r * r * r * sa * sa * sa;
    g->S2 = 0.25 * r * r * r * r * (alpha - 0.25 * sin(4.0 * alpha));
    g->Ix = (2.0 / 3.0) * r * r * r * r
            * (0.375 * alpha - 0.25 * sin(2.0 * alpha) + sin(4.0 * alpha) / 32.0);
}

/* Velocity of the body point at p, from the body's centre twist. */
static void body_point_vel(const box_geo *bx, const double tw[6], const double p[3], double v[3])
{
    double r[3], w[3];
    int i;
    for (i = 0; i < 3; ++i) r[i] = p[i] - bx->c[i];
    cross3(&tw[3], r, w);
    for (i = 0; i < 3; ++i) v[i] = tw[i] + w[i];
}

/* The full contact of body j (forces included) with the tool at the state in k, qd. */
static void eval_contact(cv_impl *m, int j, const hpfc_kin *k, const double *qd,
                         sim_cvode_contact *c)
{
    const sim_body *b = body_of(m, j);
    const sim_scene *sc = &m->scene;
    cyl_geo cy;
    box_geo bx;
    collision col;
    double tw[6], twt[6], pos[3], n[3], depth, v_rel[3], vn, vt, fr, Mpt[3] = {0, 0, 0};
    double r_app[3], mf[3];
    int i, jj;
    memset(c, 0, sizeof *c);
    c->gap = 1.0;
    if (!sim_body_present(b, m->t)) return;
    c->present = 1;
    tool_geo(m, &k->tcp, &cy);
    if (m->memo_ok[j] && m->memo_t == m->t && memcmp(&m->memo_tcp, &k->tcp, sizeof k->tcp) == 0) {
        bx = m->memo_bx[j];
        for (i = 0; i < 6; ++i) tw[i] = m->memo_tw[j][i];
        col = m->memo_col[j];
    } else {
        body_geo(m, j, m->t, &cy, &bx, tw);
        collide_body(m, j, &bx, &cy, &col);
    }
    c->gap = col.g;
    if (!col.touching) return;
    c->touching = 1;
    c->from_ccd = col.from_ccd;
    depth = col.depth;
    for (i = 0; i < 3; ++i) {
        n[i] = col.n[i];
        pos[i] = col.pos[i];
    }
    c->depth = depth;
    for (i = 0; i < 3; ++i) c->normal[i] = n[i];
    /* tool twist at the TCP */
    for (i = 0; i < 6; ++i) {
        double s = 0.0;
        for (jj = 0; jj < m->n; ++jj) s += k->J[i][jj] * qd[jj];
        twt[i] = s;
    }
    if (j == 0 && -dot3(cy.a, n) >= CV_FACE_COS && (b->shape == SIM_SHAPE_BOX || col.face_plane)) {
        /* face model: the paper's diagonal stiffness on the TCP's depth and the tilt */
        double sup[3], h, dc, np[3], s, ey[3], ex[3], tv[3], th, wrel[3], gv[3], gy, gx, ddc;
        double ka, da, kra, dra, area, Fs, Fd, Fn, P[3], M[3], Mn, Mmax, vb[3];
        seg_moments sg;
        ccd_vec3_t dir, sv;
        const double r = sc->tool_radius;
        c->face_model = 1;
        if (b->shape == SIM_SHAPE_BOX) {
            for (i = 0; i < 3; ++i) dir.v[i] = n[i];
            box_support(&bx, &dir, &sv);
            for (i = 0; i < 3; ++i) sup[i] = sv.v[i];
            h = dot3(n, sup);
        } else {
            /* the tangent plane at the foot of the face centre (docs/sim-cvode.md) */
            h = col.plane_h;
        }
        dc = h - dot3(n, k->tcp.p);
        /* n minus its component along the axis: the steepest-depth direction is -np */
        {
            double na = dot3(n, cy.a);
            for (i = 0; i < 3; ++i) np[i] = n[i] - na * cy.a[i];
        }
        s = norm3(np);
        if (s > 1e-12) {
            for (i = 0; i < 3; ++i) ey[i] = -np[i] / s;
        } else {
            for (i = 0; i < 3; ++i) ey[i] = k->tcp.R[i][0];
        }
        cross3(ey, cy.a, ex);
        /* tilt: the rotation taking the aligned axis -n onto the tool axis */
        {
            double mn[3] = {-n[0], -n[1], -n[2]};
            cross3(mn, cy.a, tv);
            th = atan2(s, -dot3(n, cy.a));
            for (i = 0; i < 3; ++i) tv[i] = s > 1e-300 ? tv[i] * th / s : 0.0;
            c->tilt[0] = tv[0] * k->tcp.R[0][0] + tv[1] * k->tcp.R[1][0] + tv[2] * k->tcp.R[2][0];
            c->tilt[1] = tv[0] * k->tcp.R[0][1] + tv[1] * k->tcp.R[1][1] + tv[2] * k->tcp.R[2][1];
        }
        segment_moments(dc, s, r, &sg);
        area = CV_PI * r * r;
        c->depth_c = dc;
        c->area_frac = sg.A / area;
        /* relative motion at the face centre */
        body_point_vel(&bx, tw, k->tcp.p, vb);
        for (i = 0; i < 3; ++i) {
            v_rel[i] = twt[i] - vb[i];
            wrel[i] = twt[3 + i] - tw[3 + i];
        }
        ddc = -dot3(n, v_rel);
        /* rate of the depth over the face: d(delta)/dt at c + rho is ddc + g . rho */
        cross3(n, wrel, gv);
        for (i = 0; i < 3; ++i) gv[i] = -gv[i];
        gy = dot3(gv, ey);
        gx = dot3(gv, ex);
        /* bed moduli per unit area from the scene's total stiffnesses: a full face gives
         * F = k delta_c + d ddelta_c and a moment k_rot (sin tilt) + d_rot (tilt rate) */
        ka = b->k / area;
        da = b->d / area;
        kra = b->k_rot / (0.25 * CV_PI * r * r * r * r);
        dra = b->d_rot / (0.25 * CV_PI * r * r * r * r);
        Fs = ka * (dc * sg.A + s * sg.S1);
        Fd = da * (ddc * sg.A + gy * sg.S1);
        Fn = Fs + Fd;
        if (Fn > 0.0) {
            /* first moment of the pressure over the face; moment about c = P x n */
            double py = ka * dc * sg.S1 + kra * s * sg.S2 + da * ddc * sg.S1 + dra * gy * sg.S2;
            double px = dra * gx * sg.Ix;
            for (i = 0; i < 3; ++i) P[i] = py * ey[i] + px * ex[i];
            cross3(P, n, M);
            /* the centre of pressure cannot leave the face */
            Mn = norm3(M);
            Mmax = Fn * r;
            if (Mn > Mmax) {
                for (i = 0; i < 3; ++i) M[i] *= Mmax / Mn;
            }
            for (i = 0; i < 3; ++i) Mpt[i] = M[i];
        } else {
            Fn = 0.0;
        }
        c->Fn = Fn;
        for (i = 0; i < 3; ++i) c->point[i] = k->tcp.p[i];
    } else {
        /* point contact: at libccd's position for an edge or corner, else midway through
         * the overlap at the deepest tool point; no rotational stiffness (a side or rim
         * contact has none worth modelling, and the paper's obstacles act by force) */
        double vtool[3], vb[3], rr[3], wr[3], Fn;
        for (i = 0; i < 3; ++i) rr[i] = pos[i] - k->tcp.p[i];
        cross3(&twt[3], rr, wr);
        body_point_vel(&bx, tw, pos, vb);
        for (i = 0; i < 3; ++i) {
            vtool[i] = twt[i] + wr[i];
            v_rel[i] = vtool[i] - vb[i];
        }
        Fn = b->k * depth - b->d * dot3(n, v_rel);
        c->Fn = Fn > 0.0 ? Fn : 0.0;
        for (i = 0; i < 3; ++i) c->point[i] = pos[i];
    }
    /* regularised Coulomb friction against the sliding velocity */
    vn = dot3(n, v_rel);
    for (i = 0; i < 3; ++i) c->v_t[i] = v_rel[i] - vn * n[i];
    vt = norm3(c->v_t);
    if (vt > 1e-9 * sc->v_slip) fr = -b->mu * c->Fn * tanh(vt / sc->v_slip) / vt;
    else fr = -b->mu * c->Fn / sc->v_slip;
    for (i = 0; i < 3; ++i) c->F[i] = c->Fn * n[i] + fr * c->v_t[i];
    /* moment about the TCP: the face model's own moment plus the force's lever */
    for (i = 0; i < 3; ++i) r_app[i] = c->point[i] - k->tcp.p[i];
    cross3(r_app, c->F, mf);
    for (i = 0; i < 3; ++i) c->M_tcp[i] = Mpt[i] + mf[i];
}

/* ---- CVODE callbacks ---- */

static int cv_rhs(sunrealtype t, N_Vector y, N_Vector yd, void *ud)
{
    cv_impl *m = (cv_impl *)ud;
    const double *Y = N_VGetArrayPointer(y);
    double *D = N_VGetArrayPointer(yd);
    const double itau = 1.0 / m->scene.servo_tau;
    int i, n = m->n;
    m->info.rhs_evals++;
    for (i = 0; i < n; ++i) {
        D[i] = Y[n + i];
        D[n + i] = (m->cmd[i] - Y[n + i]) * itau + sim_plant_cvode_disturbance(&m->scene, i, t);
    }
    return 0;
}

/* The Newton matrix I - gamma J: J = [0 I; 0 -I/tau] is constant, so nothing is written
 * here; the closed-form solver (cvode_servo_ls.h) takes gamma and inverts the matrix it
 * makes. The matrix A is CVODE's placeholder for a direct solver and stays unused. */
static int cv_linsys(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix A, sunbooleantype jok,
                     sunbooleantype *jcur, sunrealtype gamma, void *ud, N_Vector t1, N_Vector t2,
                     N_Vector t3)
{
    cv_impl *m = (cv_impl *)ud;
    (void)t;
    (void)y;
    (void)fy;
    (void)A;
    (void)jok;
    (void)t1;
    (void)t2;
    (void)t3;
    sim_cvode_servo_ls_gamma(m->LS, gamma);
    *jcur = SUNTRUE;
    return 0;
}

static int cv_roots(sunrealtype t, N_Vector y, sunrealtype *gout, void *ud)
{
    cv_impl *m = (cv_impl *)ud;
    hpfc_pose tcp;
    cyl_geo cy;
    int j;
    m->info.g_evals++;
    for (j = 0; j < m->nb; ++j) m->memo_ok[j] = 0;
    if (hpfc_kin_fk(&m->chain, N_VGetArrayPointer(y), &tcp) != HPFC_OK) return -1;
    tool_geo(m, &tcp, &cy);
    m->memo_t = t;
    m->memo_tcp = tcp;
    for (j = 0; j < m->nb; ++j) {
        if (!m->seg_present[j]) {
            gout[j] = 1.0;
            continue;
        }
        body_geo(m, j, t, &cy, &m->memo_bx[j], m->memo_tw[j]);
        collide_body(m, j, &m->memo_bx[j], &cy, &m->memo_col[j]);
        m->memo_ok[j] = 1;
        gout[j] = m->memo_col[j].g;
    }
    return 0;
}

static void cv_errh(int code, const char *module, const char *function, char *msg, void *ud)
{
    cv_impl *m = (cv_impl *)ud;
    snprintf(m->cv_msg, sizeof m->cv_msg, "%s %s (%d): %s", module, function, code, msg);
}

/* ---- bookkeeping ---- */

static void bank_steps(cv_impl *m)
{
    long ns = 0;
    if (CVodeGetNumSteps(m->mem, &ns) == CV_SUCCESS) m->info.steps += ns;
}

static int reinit(sim_plant *p, cv_impl *m)
{
    bank_steps(m);
    if (CVodeReInit(m->mem, m->t, m->y) != CV_SUCCESS) {
        snprintf(p->err, sizeof p->err, "CVodeReInit failed at t = %.9g: %s", m->t, m->cv_msg);
        return -1;
    }
    m->info.reinits++;
    m->need_reinit = 0;
    return 0;
}

static void count_event(cv_impl *m, int j, int onset)
{
    if (onset) {
        m->info.onsets++;
        m->info.body_onsets[j]++;
        m->info.t_last_onset = m->t;
    } else {
        m->info.losses++;
        m->info.body_losses[j]++;
        m->info.t_last_loss = m->t;
    }
    m->in_contact[j] = onset;
}

/* 1 when the tool intersects body j at the current state (for presence events). */
static int touching_now(cv_impl *m, int j, int *ok)
{
    hpfc_pose tcp;
    cyl_geo cy;
    box_geo bx;
    collision col;
    double tw[6];
    *ok = hpfc_kin_fk(&m->chain, N_VGetArrayPointer(m->y), &tcp) == HPFC_OK;
    if (!*ok) return 0;
    tool_geo(m, &tcp, &cy);
    body_geo(m, j, m->t, &cy, &bx, tw);
    collide_body(m, j, &bx, &cy, &col);
    return col.touching;
}

/* Applies presence changes at the current time: a body appearing onto the tool or
 * vanishing from under it is an event, and the root functions jump, so CVODE restarts. */
static int sync_presence(sim_plant *p, cv_impl *m)
{
    int j, ok = 1;
    for (j = 0; j < m->nb; ++j) {
        int pr = sim_body_present(body_of(m, j), m->t);
        if (pr == m->seg_present[j]) continue;
        m->seg_present[j] = pr;
        m->need_reinit = 1;
        if (pr) {
            if (touching_now(m, j, &ok)) count_event(m, j, 1);
            if (!ok) {
                snprintf(p->err, sizeof p->err, "kinematics failed at t = %.9g", m->t);
                return -1;
            }
        } else if (m->in_contact[j]) {
            count_event(m, j, 0);
        }
    }
    return 0;
}

/* Earliest presence change in (t, t_end], else t_end. */
static double next_stop(const cv_impl *m, double t_end)
{
    double ts = t_end;
    int j;
    for (j = 0; j < m->nb; ++j) {
        const sim_body *b = body_of(m, j);
        if (b->t_on > m->t && b->t_on < ts) ts = b->t_on;
        if (b->t_off > m->t && b->t_off < ts) ts = b->t_off;
    }
    return ts;
}

/* ---- the plant table ---- */

static int cvode_step(sim_plant *p, const double *qd_cmd, double dt);

static cv_impl *impl_of(const sim_plant *p)
{
    if (!p || !p->impl || p->step != cvode_step) return NULL;
    return (cv_impl *)p->impl;
}

static int cvode_step(sim_plant *p, const double *qd_cmd, double dt)
{
    cv_impl *m = impl_of(p);
    double t_end;
    int i, nroots = 0;
    if (!m) return -1;
    if (!qd_cmd || !(isfinite(dt) && dt > 0.0)) {
        snprintf(p->err, sizeof p->err, "step: need a command and a finite dt > 0");
        return -1;
    }
    for (i = 0; i < m->n; ++i) {
        if (!isfinite(qd_cmd[i])) {
            snprintf(p->err, sizeof p->err, "step: qd_cmd[%d] is not finite", i);
            return -1;
        }
    }
    /* the command is held over the step: a change is a jump in the vector field, so the
     * BDF history is restarted; an unchanged command lets CVODE carry on at full order */
    for (i = 0; i < m->n; ++i) {
        if (qd_cmd[i] != m->cmd[i]) {
            m->cmd[i] = qd_cmd[i];
            m->need_reinit = 1;
        }
    }
    if (dt != m->maxstep) {
        /* never step over a plant period: root finding sees every sign change on that grid */
        if (CVodeSetMaxStep(m->mem, dt) != CV_SUCCESS
            || CVodeSetInitStep(m->mem, CV_H0_FRAC * dt) != CV_SUCCESS) {
            snprintf(p->err, sizeof p->err, "CVodeSetMaxStep failed: %s", m->cv_msg);
            return -1;
        }
        m->maxstep = dt;
    }
    t_end = m->t + dt;
    while (m->t < t_end) {
        double ts, tret = m->t;
        int flag;
        if (sync_presence(p, m) != 0) return -1;
        if (m->need_reinit && reinit(p, m) != 0) return -1;
        ts = next_stop(m, t_end);
        if (ts - m->t <= 64.0 * DBL_EPSILON * (fabs(m->t) > 1.0 ? fabs(m->t) : 1.0)) {
            /* a sliver below CVODE's time resolution: nothing moves in it */
            m->t = ts;
            m->need_reinit = 1;
            continue;
        }
        if (CVodeSetStopTime(m->mem, ts) != CV_SUCCESS) {
            snprintf(p->err, sizeof p->err, "CVodeSetStopTime failed: %s", m->cv_msg);
            return -1;
        }
        flag = CVode(m->mem, ts, m->y, &tret, CV_NORMAL);
        if (flag < 0) {
            snprintf(p->err, sizeof p->err, "CVode failed (%d) at t = %.9g: %s", flag, m->t,
                     m->cv_msg);
            return -1;
        }
        m->t = tret;
        if (flag == CV_ROOT_RETURN) {
            int j;
            m->info.roots++;
            if (++nroots > CV_MAX_ROOTS_PER_STEP) {
                snprintf(p->err, sizeof p->err,
                         "more than %d contact events in one step at t = %.9g",
                         CV_MAX_ROOTS_PER_STEP, m->t);
                return -1;
            }
            if (CVodeGetRootInfo(m->mem, m->rootsfound) != CV_SUCCESS) {
                snprintf(p->err, sizeof p->err, "CVodeGetRootInfo failed: %s", m->cv_msg);
                return -1;
            }
            for (j = 0; j < m->nb; ++j) {
                /* g falling through 0 is an onset, rising a loss */
                int onset = m->rootsfound[j] < 0;
                if (m->rootsfound[j] != 0 && onset != m->in_contact[j]) count_event(m, j, onset);
            }
            /* The arm's own vector field does not see the contact, but the restart puts
             * the next root search on fresh g values at the event and costs one BDF
             * restart per event, which are rare. */
            m->need_reinit = 1;
        } else {
            m->t = ts;
        }
    }
    m->t = t_end;
    return sync_presence(p, m);
}

static int cvode_read(sim_plant *p, sim_plant_state *s)
{
    cv_impl *m = impl_of(p);
    const sim_scene *sc;
    const double *Y;
    hpfc_kin k;
    hpfc_pose Ts;
    double F[3] = {0, 0, 0}, M[3] = {0, 0, 0}, W[3], cg[3], r[3], x[3];
    int i, j;
    if (!m || !s) return -1;
    sc = &m->scene;
    Y = N_VGetArrayPointer(m->y);
    if (hpfc_kin_eval(&m->chain, Y, &k) != HPFC_OK) {
        snprintf(p->err, sizeof p->err, "read: kinematics failed at t = %.9g", m->t);
        return -1;
    }
    memset(s, 0, sizeof *s);
    s->t = m->t;
    s->n = m->n;
    for (i = 0; i < m->n; ++i) {
        s->q[i] = Y[i];
        s->qd[i] = Y[m->n + i];
    }
    hpfc_pose_mul(&k.flange, &m->chain.sensor, &Ts);
    for (j = 0; j < m->nb; ++j) {
        sim_cvode_contact c;
        eval_contact(m, j, &k, &Y[m->n], &c);
        if (!c.touching) continue;
        if (j == 0) {
            s->target_contact = 1;
            for (i = 0; i < 3; ++i) s->contact_F[i] = -c.F[i];
        } else {
            s->obstacle_contact = 1;
            for (i = 0; i < 3; ++i) s->obstacle_F[i] -= c.F[i];
        }
        /* load on the sensor: the contact wrench carried through the rigid tool */
        for (i = 0; i < 3; ++i) {
            F[i] += c.F[i];
            r[i] = k.tcp.p[i] - Ts.p[i];
        }
        cross3(r, c.F, x);
        for (i = 0; i < 3; ++i) M[i] += c.M_tcp[i] + x[i];
    }
    /* the tool's weight at its centre, which a real sensor sees too */
    W[0] = W[1] = 0.0;
    W[2] = -sc->tool_mass * sc->gravity;
    for (i = 0; i < 3; ++i) cg[i] = k.tcp.p[i] - 0.5 * sc->tool_length * k.tcp.R[i][2] - Ts.p[i];
    cross3(cg, W, x);
    for (i = 0; i < 3; ++i) {
        F[i] += W[i];
        M[i] += x[i];
    }
    for (i = 0; i < 3; ++i) {
        s->wrench_s[i] = Ts.R[0][i] * F[0] + Ts.R[1][i] * F[1] + Ts.R[2][i] * F[2];
        s->wrench_s[3 + i] = Ts.R[0][i] * M[0] + Ts.R[1][i] * M[1] + Ts.R[2][i] * M[2];
    }
    return 0;
}

static void free_impl(cv_impl *m)
{
    if (!m) return;
    if (m->mem) CVodeFree(&m->mem);
    if (m->LS) SUNLinSolFree(m->LS);
    if (m->A) SUNMatDestroy(m->A);
    if (m->y) N_VDestroy(m->y);
    if (m->atol) N_VDestroy(m->atol);
    if (m->ctx) SUNContext_Free(&m->ctx);
    free(m);
}

static void cvode_destroy(sim_plant *p)
{
    cv_impl *m = impl_of(p);
    if (!m) return;
    free_impl(m);
    p->impl = NULL;
}

static int scene_ok(const sim_scene *s, char *err, size_t len)
{
    int j;
    if (!(isfinite(s->servo_tau) && s->servo_tau > 0.0)) {
        snprintf(err, len, "scene: servo_tau must be > 0");
        return 0;
    }
    if (!(isfinite(s->tool_radius) && s->tool_radius > 0.0 && isfinite(s->tool_length)
          && s->tool_length > 0.0)) {
        snprintf(err, len, "scene: tool radius and length must be > 0");
        return 0;
    }
    if (!(isfinite(s->v_slip) && s->v_slip > 0.0)) {
        snprintf(err, len, "scene: v_slip must be > 0");
        return 0;
    }
    if (!(isfinite(s->dist_amp) && isfinite(s->dist_freq) && isfinite(s->tool_mass)
          && isfinite(s->gravity))) {
        snprintf(err, len, "scene: non-finite disturbance, tool mass or gravity");
        return 0;
    }
    if (s->nobst < 0 || s->nobst > SIM_MAX_OBST) {
        snprintf(err, len, "scene: nobst must be in 0..%d", SIM_MAX_OBST);
        return 0;
    }
    for (j = 0; j <= s->nobst; ++j) {
        const sim_body *b = j == 0 ? &s->target : &s->obst[j - 1];
        int i;
        for (i = 0; i < 3; ++i) {
            if (!(isfinite(b->size[i]) && b->size[i] > 0.0 && isfinite(b->center[i])
                  && isfinite(b->rpy[i]))) {
                snprintf(err, len, "scene: body %d has a bad size, centre or rpy", j);
                return 0;
            }
        }
        if (!(isfinite(b->k) && b->k >= 0.0 && isfinite(b->d) && b->d >= 0.0
              && isfinite(b->k_rot) && b->k_rot >= 0.0 && isfinite(b->d_rot) && b->d_rot >= 0.0
              && isfinite(b->mu) && b->mu >= 0.0)) {
            snprintf(err, len, "scene: body %d has a bad contact parameter", j);
            return 0;
        }
        if (!sim_shape_valid(s, b)) {
            snprintf(err, len, "scene: body %d: shape %s without its dimensions or file", j,
                     sim_shape_name(b->shape));
            return 0;
        }
    }
    return 1;
}

int sim_plant_cvode_create(sim_plant *p, const sim_scene *scene, const hpfc_chain *chain,
                           const double *q0)
{
    cv_impl *m;
    double *Y, *AT;
    sunindextype N;
    int i, j, ok;
    if (!p) return -1;
    memset(p, 0, sizeof *p);
    p->name = "cvode";
    if (!scene || !chain || !q0) {
        snprintf(p->err, sizeof p->err, "create: NULL argument");
        return -1;
    }
    if (!scene_ok(scene, p->err, sizeof p->err)) return -1;
    m = (cv_impl *)calloc(1, sizeof *m);
    if (!m) {
        snprintf(p->err, sizeof p->err, "create: out of memory");
        return -1;
    }
    /* private copies: the plant's world cannot change under it */
    m->scene = *scene;
    m->chain = *chain;
    if (hpfc_chain_init(&m->chain) != HPFC_OK) {
        snprintf(p->err, sizeof p->err, "create: invalid chain");
        free(m);
        return -1;
    }
    m->n = m->chain.n;
    m->nb = 1 + scene->nobst;
    for (i = 0; i < m->n; ++i) {
        if (!isfinite(q0[i])) {
            snprintf(p->err, sizeof p->err, "create: q0[%d] is not finite", i);
            free(m);
            return -1;
        }
    }
    m->info.t_last_onset = m->info.t_last_loss = -1e300;
    for (j = 0; j < m->nb; ++j) {
        double tw[6];
        m->still[j] = body_of(m, j)->motion.nkeys == 0;
        if (m->still[j]) sim_body_pose(body_of(m, j), 0.0, &m->still_pose[j], tw);
    }
    CCD_INIT(&m->ccd);
    m->ccd.support1 = box_support;
    m->ccd.support2 = cyl_support;
    m->ccd.center1 = box_center;
    m->ccd.center2 = cyl_center;
    m->ccd.mpr_tolerance = CV_MPR_TOL;
    m->ccd.max_iterations = CV_MPR_MAX_IT;
    CCD_INIT(&m->ccd_convex);
    m->ccd_convex.support1 = cyl_support;
    m->ccd_convex.support2 = cyl_support;
    m->ccd_convex.center1 = cyl_center;
    m->ccd_convex.center2 = cyl_center;
    m->ccd_convex.mpr_tolerance = CV_MPR_TOL;
    m->ccd_convex.max_iterations = CV_MPR_MAX_IT;

    N = (sunindextype)(2 * m->n);
    ok = SUNContext_Create(NULL, &m->ctx) == 0;
    if (ok) ok = (m->y = N_VNew_Serial(N, m->ctx)) != NULL;
    if (ok) ok = (m->atol = N_VNew_Serial(N, m->ctx)) != NULL;
    /* the library's vector arithmetic, optimised; CVODE's vectors are clones of these */
    if (ok) ok = sim_cvode_nvector_ops(m->y) == 0 && sim_cvode_nvector_ops(m->atol) == 0;
    if (ok) {
        Y = N_VGetArrayPointer(m->y);
        AT = N_VGetArrayPointer(m->atol);
        for (i = 0; i < m->n; ++i) {
            Y[i] = q0[i];
            Y[m->n + i] = 0.0;
            AT[i] = CV_ATOL_Q;
            AT[m->n + i] = CV_ATOL_QD;
        }
        ok = (m->mem = CVodeCreate(CV_BDF, m->ctx)) != NULL;
    }
    if (ok) ok = CVodeSetErrHandlerFn(m->mem, cv_errh, m) == CV_SUCCESS;
    if (ok) ok = CVodeInit(m->mem, cv_rhs, 0.0, m->y) == CV_SUCCESS;
    if (ok) ok = CVodeSVtolerances(m->mem, CV_RTOL, m->atol) == CV_SUCCESS;
    if (ok) ok = CVodeSetUserData(m->mem, m) == CV_SUCCESS;
    if (ok) ok = (m->A = SUNDenseMatrix(N, N, m->ctx)) != NULL;
    if (ok) ok = (m->LS = sim_cvode_servo_ls(m->n, m->scene.servo_tau, m->ctx)) != NULL;
    if (ok) ok = CVodeSetLinearSolver(m->mem, m->LS, m->A) == CV_SUCCESS;
    if (ok) ok = CVodeSetLinSysFn(m->mem, cv_linsys) == CV_SUCCESS;
    if (ok) ok = CVodeSetMaxNumSteps(m->mem, 20000L) == CV_SUCCESS;
    if (ok) ok = CVodeRootInit(m->mem, m->nb, cv_roots) == CV_SUCCESS;
    if (ok) ok = CVodeSetNoInactiveRootWarn(m->mem) == CV_SUCCESS;
    if (!ok) {
        snprintf(p->err, sizeof p->err, "create: SUNDIALS setup failed: %s", m->cv_msg);
        free_impl(m);
        return -1;
    }
    /* the world at t = 0: who is there, who touches (not counted as onsets) */
    for (j = 0; j < m->nb; ++j) {
        m->seg_present[j] = sim_body_present(body_of(m, j), 0.0);
        if (m->seg_present[j]) {
            m->in_contact[j] = touching_now(m, j, &ok);
            if (!ok) {
                snprintf(p->err, sizeof p->err, "create: kinematics failed at q0");
                free_impl(m);
                return -1;
            }
        }
    }
    p->impl = m;
    p->step = cvode_step;
    p->read = cvode_read;
    p->destroy = cvode_destroy;
    return 0;
}

int sim_plant_cvode_events(const sim_plant *p, int *onsets, int *losses)
{
    const cv_impl *m = impl_of(p);
    if (!m) return -1;
    if (onsets) *onsets = m->info.onsets;
    if (losses) *losses = m->info.losses;
    return 0;
}

int sim_plant_cvode_info(const sim_plant *p, sim_cvode_info *info)
{
    const cv_impl *m = impl_of(p);
    long ns = 0;
    if (!m || !info) return -1;
    *info = m->info;
    if (CVodeGetNumSteps(m->mem, &ns) == CV_SUCCESS) info->steps += ns;
    return 0;
}

int sim_plant_cvode_contact(sim_plant *p, int body, sim_cvode_contact *c)
{
    cv_impl *m = impl_of(p);
    hpfc_kin k;
    const double *Y;
    if (!m || !c) return -1;
    if (body < 0 || body >= m->nb) {
        snprintf(p->err, sizeof p->err, "contact: body %d out of range", body);
        return -1;
    }
    Y = N_VGetArrayPointer(m->y);
    if (hpfc_kin_eval(&m->chain, Y, &k) != HPFC_OK) {
        snprintf(p->err, sizeof p->err, "contact: kinematics failed");
        return -1;
    }
    eval_contact(m, body, &k, &Y[m->n], c);
    return 0;
}
