/* Tests of the SUNDIALS CVODE compliant-contact plant against closed-form answers: the
 * servo lag (with and without the disturbance), the contact force and the sensor load,
 * the tilt torque, the elastic bed under partial contact, friction, damping, an edge
 * contact and a face contact (made without libccd) against a brute-force oracle, and the
 * times CVODE's root finding gives to contact onsets and losses. Figures are printed
 * (docs/sim-cvode.md quotes them). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "cvode_plant.h"
#include "hpfc/robots.h"

#define PI 3.14159265358979323846
#define DT 0.001

static const double Q0[7] = {0.003, -0.577, 0.002, 2.044, 0.104, 0.067, 3.382};
static const double ZERO7[7] = {0, 0, 0, 0, 0, 0, 0};

static void sawyer(hpfc_chain *ch, hpfc_pose *tcp)
{
    assert_int_equal(hpfc_robot_sawyer(ch), HPFC_OK);
    assert_int_equal(hpfc_kin_fk(ch, Q0, tcp), HPFC_OK);
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static void col(const hpfc_pose *T, int j, double v[3])
{
    v[0] = T->R[0][j];
    v[1] = T->R[1][j];
    v[2] = T->R[2][j];
}

/* rpy with R = Rz(yaw) Ry(pitch) Rx(roll) */
static void rpy_of(double R[3][3], double rpy[3])
{
    rpy[0] = atan2(R[2][1], R[2][2]);
    rpy[1] = atan2(-R[2][0], sqrt(R[0][0] * R[0][0] + R[1][0] * R[1][0]));
    rpy[2] = atan2(R[1][0], R[0][0]);
}

/* v rotated by angle about unit axis u (Rodrigues) */
static void rotate(const double u[3], double angle, const double v[3], double out[3])
{
    double c = cos(angle), s = sin(angle), uxv[3], ud = dot3(u, v);
    int i;
    cross3(u, v, uxv);
    for (i = 0; i < 3; ++i) out[i] = v[i] * c + uxv[i] * s + u[i] * ud * (1.0 - c);
}

/* A scene whose target's top face is tilted by beta about tool x from the tool face at
 * q0, the TCP depth below it along its normal; box x = tool x. No weight, no
 * disturbance. */
static void aligned_scene(sim_scene *sc, const hpfc_pose *tcp, double depth, double beta)
{
    double xt[3], zt[3], mz[3], n[3], yb[3], R[3][3];
    int i;
    sim_scene_default(sc, tcp);
    sc->tool_mass = 0.0;
    col(tcp, 0, xt);
    col(tcp, 2, zt);
    for (i = 0; i < 3; ++i) mz[i] = -zt[i];
    rotate(xt, beta, mz, n);
    cross3(n, xt, yb);
    for (i = 0; i < 3; ++i) {
        R[i][0] = xt[i];
        R[i][1] = yb[i];
        R[i][2] = n[i];
    }
    rpy_of(R, sc->target.rpy);
    for (i = 0; i < 3; ++i)
        sc->target.center[i] = tcp->p[i] + (depth - 0.5 * sc->target.size[2]) * n[i];
}

static void make(sim_plant *p, const sim_scene *sc, const hpfc_chain *ch)
{
    int rc = sim_plant_cvode_create(p, sc, ch, Q0);
    if (rc != 0) print_message("create: %s\n", p->err);
    assert_int_equal(rc, 0);
}

static void run(sim_plant *p, const double *cmd, int steps)
{
    int i;
    for (i = 0; i < steps; ++i) {
        int rc = p->step(p, cmd, DT);
        if (rc != 0) print_message("step: %s\n", p->err);
        assert_int_equal(rc, 0);
    }
}

/* First-order servo lag from (q_a, qd_a) under command c, disturbance A sin(w t + ph):
 * the closed-form solution at time t (segment started at t_a). */
static void servo_exact(double q_a, double qd_a, double c, double t_a, double t, double tau,
                        double A, double w, double ph, double *q, double *qd)
{
    double u = t - t_a, e = exp(-u / tau);
    double K = A * tau / (1.0 + w * w * tau * tau);
    double xp = K * (sin(w * t + ph) - w * tau * cos(w * t + ph));
    double xpa = K * (sin(w * t_a + ph) - w * tau * cos(w * t_a + ph));
    double Ixp = (A == 0.0) ? 0.0
                            : K * ((cos(w * t_a + ph) - cos(w * t + ph)) / w
                                   - tau * (sin(w * t + ph) - sin(w * t_a + ph)));
    double C = qd_a - c - xpa;
    *qd = c + xp + C * e;
    *q = q_a + c * u + Ixp + C * tau * (1.0 - e);
}

static void servo_case(double amp, double *eqd, double *eq, double *dist_effect)
{
    hpfc_chain ch;
    hpfc_pose tcp;
    sim_scene sc;
    sim_plant p;
    sim_plant_state s;
    const double cmd[7] = {0.3, -0.2, 0.1, 0.25, -0.15, 0.05, 0.4};
    double w;
    int i, j;
    sawyer(&ch, &tcp);
    sim_scene_default(&sc, &tcp);
    sc.target.t_on = 1e300; /* no contact: the joints alone */
    sc.dist_amp = amp;
    sc.dist_freq = 3.0;
    w = 2.0 * PI * sc.dist_freq;
    make(&p, &sc, &ch);
    *eqd = *eq = *dist_effect = 0.0;
    for (i = 1; i <= 300; ++i) {
        run(&p, cmd, 1);
        assert_int_equal(p.read(&p, &s), 0);
        assert_true(fabs(s.t - i * DT) < 1e-12);
        for (j = 0; j < 7; ++j) {
            double q, qd, q_nd, qd_nd;
            servo_exact(Q0[j], 0.0, cmd[j], 0.0, s.t, sc.servo_tau, amp, w,
                        sim_plant_cvode_dist_phase(j), &q, &qd);
            servo_exact(Q0[j], 0.0, cmd[j], 0.0, s.t, sc.servo_tau, 0.0, w, 0.0, &q_nd, &qd_nd);
            if (fabs(s.qd[j] - qd) > *eqd) *eqd = fabs(s.qd[j] - qd);
            if (fabs(s.q[j] - q) > *eq) *eq = fabs(s.q[j] - q);
            if (fabs(qd - qd_nd) > *dist_effect) *dist_effect = fabs(qd - qd_nd);
        }
    }
    p.destroy(&p);
}

static void test_servo_step(void **st)
{
    double eqd, eq, de;
    (void)st;
    servo_case(0.0, &eqd, &eq, &de);
    print_message("servo step: max |qd - exact| %.3g rad/s, max |q - exact| %.3g rad\n", eqd, eq);
    assert_true(eqd < 1e-6);
    assert_true(eq < 1e-8);
}

static void test_servo_disturbance(void **st)
{
    double eqd, eq, de;
    (void)st;
    servo_case(2.0, &eqd, &eq, &de);
    print_message("servo + disturbance: max |qd - exact| %.3g rad/s, max |q - exact| %.3g rad "
                  "(the disturbance moves qd by up to %.3g rad/s)\n", eqd, eq, de);
    assert_true(de > 1e-2);    /* the disturbance is really there */
    assert_true(eqd < 1e-6);
    assert_true(eq < 1e-8);
    assert_true(fabs(sim_plant_cvode_disturbance(&(sim_scene){.dist_amp = 0.0}, 3, 0.7)) == 0.0);
}

/* The sensor frame at q0: flange * sensor. */
static void sensor_pose(const hpfc_chain *ch, hpfc_pose *Ts)
{
    hpfc_kin k;
    assert_int_equal(hpfc_kin_eval(ch, Q0, &k), HPFC_OK);
    hpfc_pose_mul(&k.flange, &ch->sensor, Ts);
}

static void to_frame(const hpfc_pose *T, const double v[3], double out[3])
{
    int i;
    for (i = 0; i < 3; ++i) out[i] = T->R[0][i] * v[0] + T->R[1][i] * v[1] + T->R[2][i] * v[2];
}

static void test_contact_depth(void **st)
{
    /* the default target raised 2 mm: the TCP is 2 mm deep; the tool is tilted 2.2 deg
     * at q0, so the rim goes 2.8 mm deep but the whole face is in contact */
    hpfc_chain ch;
    hpfc_pose tcp, Ts;
    sim_scene sc;
    sim_plant p;
    sim_plant_state s;
    sim_cvode_contact c;
    double Fexp[3], Fs[3], Fn, mg, depth = 0.002;
    int i;
    (void)st;
    sawyer(&ch, &tcp);
    sensor_pose(&ch, &Ts);
    sim_scene_default(&sc, &tcp);
    sc.target.center[2] += depth;
    make(&p, &sc, &ch);
    run(&p, ZERO7, 10);
    assert_int_equal(p.read(&p, &s), 0);
    assert_int_equal(sim_plant_cvode_contact(&p, 0, &c), 0);
    assert_int_equal(s.target_contact, 1);
    assert_int_equal(s.obstacle_contact, 0);
    assert_int_equal(c.face_model, 1);
    assert_true(c.area_frac > 0.999999);
    /* contact_F is the tool's force ON the target: down */
    Fn = sqrt(dot3(s.contact_F, s.contact_F));
    print_message("contact: |F| %.9g N vs k*depth %.9g N (err %.2g), deepest point %.6f mm, "
                  "centre depth %.9f mm, normal (%.2g %.2g %.9f)\n",
                  Fn, sc.target.k * depth, Fn / (sc.target.k * depth) - 1.0, c.depth * 1e3,
                  c.depth_c * 1e3, c.normal[0], c.normal[1], c.normal[2]);
    assert_true(fabs(Fn - sc.target.k * depth) < 0.01 * sc.target.k * depth);
    assert_true(s.contact_F[2] < 0.0);
    assert_true(fabs(c.depth_c - depth) < 1e-9);
    /* libccd's depth is the deepest rim point: centre depth + r sin(tilt) */
    {
        double tilt = sqrt(c.tilt[0] * c.tilt[0] + c.tilt[1] * c.tilt[1]);
        assert_true(fabs(c.depth - (depth + sc.tool_radius * sin(tilt))) < 1e-9);
        assert_true(fabs(c.gap + c.depth) < 1e-15);
    }
    /* sensor: the surface pushes the tool towards the flange, the weight pulls it away */
    mg = sc.tool_mass * sc.gravity;
    Fexp[0] = Fexp[1] = 0.0;
    Fexp[2] = sc.target.k * depth - mg;
    to_frame(&Ts, Fexp, Fs);
    print_message("sensor force (%.4f %.4f %.4f) N, expected (%.4f %.4f %.4f) N\n",
                  s.wrench_s[0], s.wrench_s[1], s.wrench_s[2], Fs[0], Fs[1], Fs[2]);
    assert_true(s.wrench_s[2] < 0.0);
    for (i = 0; i < 3; ++i) assert_true(fabs(s.wrench_s[i] - Fs[i]) < 0.01 * fabs(Fs[2]));
    p.destroy(&p);
}

static void test_sensor_load_weight(void **st)
{
    /* no contact: the sensor carries only the weight, at the tool's centre */
    hpfc_chain ch;
    hpfc_pose tcp, Ts;
    sim_scene sc;
    sim_plant p;
    sim_plant_state s;
    double W[3], r[3], M[3], Fs[3], Ms[3];
    int i;
    (void)st;
    sawyer(&ch, &tcp);
    sensor_pose(&ch, &Ts);
    sim_scene_default(&sc, &tcp);
    sc.target.t_on = 1e300;
    make(&p, &sc, &ch);
    assert_int_equal(p.read(&p, &s), 0);
    W[0] = W[1] = 0.0;
    W[2] = -sc.tool_mass * sc.gravity;
    for (i = 0; i < 3; ++i) r[i] = tcp.p[i] - 0.5 * sc.tool_length * tcp.R[i][2] - Ts.p[i];
    cross3(r, W, M);
    to_frame(&Ts, W, Fs);
    to_frame(&Ts, M, Ms);
    for (i = 0; i < 3; ++i) {
        assert_true(fabs(s.wrench_s[i] - Fs[i]) < 1e-12);
        assert_true(fabs(s.wrench_s[3 + i] - Ms[i]) < 1e-12);
    }
    assert_true(s.wrench_s[2] > 0.9 * sc.tool_mass * sc.gravity); /* tool hangs below */
    assert_int_equal(s.target_contact, 0);
    p.destroy(&p);
}

/* The tool wrench about the TCP in the tool (= sensor) axes, from the sensor reading. */
static void tcp_wrench_from_sensor(const hpfc_chain *ch, const sim_plant_state *s, double F[3],
                                   double T[3])
{
    /* TCP offset from the sensor origin in the sensor frame */
    const double *r = ch->tcp.p;
    double rxF[3];
    int i;
    for (i = 0; i < 3; ++i) F[i] = s->wrench_s[i];
    cross3(r, F, rxF);
    for (i = 0; i < 3; ++i) T[i] = s->wrench_s[3 + i] - rxF[i];
}

static void test_tilt_torque(void **st)
{
    /* surface tilted by beta about tool x: the tool is at -beta from aligned, so the
     * surface pushes it back with +k_rot beta about tool x (full face in contact) */
    hpfc_chain ch;
    hpfc_pose tcp;
    sim_scene sc;
    sim_plant p;
    sim_plant_state s;
    sim_cvode_contact c;
    const double betas[2] = {0.02, -0.05};
    double F[3], T[3];
    int b;
    (void)st;
    sawyer(&ch, &tcp);
    for (b = 0; b < 2; ++b) {
        double beta = betas[b], expT;
        aligned_scene(&sc, &tcp, 0.002, beta);
        make(&p, &sc, &ch);
        assert_int_equal(p.read(&p, &s), 0);
        assert_int_equal(sim_plant_cvode_contact(&p, 0, &c), 0);
        tcp_wrench_from_sensor(&ch, &s, F, T);
        expT = sc.target.k_rot * beta;
        print_message("tilt %+.3f rad: reported tilt (%.6f %.2g) rad, torque about tool x %.6f "
                      "N m vs k_rot*beta %.6f (err %.2g), Ty %.2g, Fz %.4f N\n",
                      beta, c.tilt[0], c.tilt[1], T[0], expT, T[0] / expT - 1.0, T[1], F[2]);
        assert_true(fabs(c.tilt[0] + beta) < 1e-9);
        assert_true(fabs(c.tilt[1]) < 1e-9);
        assert_true(fabs(T[0] - expT) < 0.05 * fabs(expT));
        assert_true(fabs(T[1]) < 1e-3 * fabs(expT));
        /* full contact: the normal force is still k * centre depth */
        assert_true(fabs(-F[2] - sc.target.k * 0.002) < 0.01 * sc.target.k * 0.002);
        p.destroy(&p);
    }
}

static void test_partial_face_contact(void **st)
{
    /* a tilt large enough that part of the face lifts off: force and moment against a
     * brute-force sum of the elastic bed over a 801 x 801 grid on the face disc */
    hpfc_chain ch;
    hpfc_pose tcp;
    sim_scene sc;
    sim_plant p;
    sim_plant_state s;
    sim_cvode_contact c;
    const double beta = 0.15, depth = 0.002;
    double F[3], T[3], r, s_t, ka, kra, Fsum = 0.0, Msum = 0.0, cnt = 0.0, tot = 0.0;
    int i, j;
    (void)st;
    sawyer(&ch, &tcp);
    aligned_scene(&sc, &tcp, depth, beta);
    make(&p, &sc, &ch);
    assert_int_equal(p.read(&p, &s), 0);
    assert_int_equal(sim_plant_cvode_contact(&p, 0, &c), 0);
    tcp_wrench_from_sensor(&ch, &s, F, T);
    r = sc.tool_radius;
    s_t = sin(beta);
    ka = sc.target.k / (PI * r * r);
    kra = sc.target.k_rot / (0.25 * PI * r * r * r * r);
    for (i = 0; i <= 800; ++i)
        for (j = 0; j <= 800; ++j) {
            double x = r * (i / 400.0 - 1.0), y = r * (j / 400.0 - 1.0);
            double dA = (r / 400.0) * (r / 400.0), dep;
            if (x * x + y * y > r * r) continue;
            tot += dA;
            dep = depth + s_t * y; /* y along the steepest-depth direction */
            if (dep <= 0.0) continue;
            cnt += dA;
            Fsum += ka * dep * dA;
            /* default scene: kra == ka, so the bed is uniform */
            Msum += ka * dep * y * dA;
        }
    assert_true(fabs(kra / ka - 1.0) < 1e-12);
    print_message("partial contact (tilt %.2f): area %.4f vs %.4f, Fn %.5f vs %.5f N, "
                  "|T| %.6f vs %.6f N m\n", beta, c.area_frac, cnt / tot, c.Fn, Fsum, fabs(T[0]), Msum * cos(beta));
    assert_true(c.area_frac < 0.99 && c.area_frac > 0.5);
    assert_true(fabs(c.area_frac - cnt / tot) < 0.005);
    assert_true(fabs(c.Fn - Fsum) < 0.005 * Fsum);
    /* the moment vector is P x n, |P x n| = |P| cos(tilt) */
    assert_true(fabs(fabs(T[0]) - Msum * cos(beta)) < 0.005 * Msum);
    assert_true(T[0] > 0.0);
    p.destroy(&p);
}

static void test_friction(void **st)
{
    /* tool still, 2 mm deep; the target slides along tool x under it (cosine ramp, at
     * its peak speed, constant to first order, at mid-ramp): friction drags the tool
     * along with mu Fn tanh(v / v_slip); the sensor sees it with a 10 mm lever */
    hpfc_chain ch;
    hpfc_pose tcp;
    sim_scene sc;
    sim_plant p;
    sim_plant_state s;
    sim_cvode_contact c;
    const double speeds[3] = {0.001, 0.002, 0.02};
    double xt[3], F[3], T[3];
    int k, i;
    (void)st;
    sawyer(&ch, &tcp);
    col(&tcp, 0, xt);
    for (k = 0; k < 3; ++k) {
        const double Tr = 1.0, v = speeds[k], X = 2.0 * v * Tr / PI;
        double key[6] = {0, 0, 0, 0, 0, 0}, Fn, Ft, expFt, lever;
        aligned_scene(&sc, &tcp, 0.002, 0.0);
        for (i = 0; i < 3; ++i) key[i] = X * xt[i];
        assert_int_equal(sim_motion_add(&sc.target.motion, Tr, key), 0);
        make(&p, &sc, &ch);
        run(&p, ZERO7, 500);
        assert_int_equal(p.read(&p, &s), 0);
        assert_int_equal(sim_plant_cvode_contact(&p, 0, &c), 0);
        tcp_wrench_from_sensor(&ch, &s, F, T);
        Fn = -s.wrench_s[2];
        Ft = s.wrench_s[0];
        expFt = sc.target.mu * Fn * tanh(v / sc.v_slip);
        lever = s.wrench_s[4] / Ft;
        print_message("friction at %.3f m/s: Ft %.6f N vs mu Fn tanh(v/v_slip) %.6f N "
                      "(err %.2g), Fn %.5f N, lever about the sensor %.4f mm\n",
                      v, Ft, expFt, Ft / expFt - 1.0, Fn, lever * 1e3);
        assert_true(fabs(Ft - expFt) < 0.01 * expFt);
        assert_true(fabs(Fn - sc.target.k * 0.002) < 0.01 * sc.target.k * 0.002);
        assert_true(fabs(s.wrench_s[1]) < 1e-6 * Fn);
        /* lateral force at the tool face: 10 mm below the sensor origin */
        assert_true(fabs(lever - ch.tcp.p[2]) < 1e-6);
        assert_true(fabs(T[0]) < 1e-9 && fabs(T[1]) < 1e-9);
        p.destroy(&p);
    }
}

/* Lowest point of the face-down tool along n relative to the plane n.x = h at q. */
static double face_gap(const hpfc_chain *ch, const double *q, const double n[3], double h,
                       double r)
{
    hpfc_pose T;
    double a[3], na;
    assert_int_equal(hpfc_kin_fk(ch, q, &T), HPFC_OK);
    col(&T, 2, a);
    na = dot3(n, a);
    return dot3(n, T.p) - h - r * sqrt(1.0 - na * na);
}

/* joint state of a constant-command segment from (qa, qda) at ta, at time t */
static void seg_state(const double *qa, const double *qda, const double *cmd, double ta,
                      double t, double tau, double *q)
{
    int j;
    for (j = 0; j < 7; ++j) {
        double qd;
        servo_exact(qa[j], qda[j], cmd[j], ta, t, tau, 0.0, 1.0, 0.0, &q[j], &qd);
    }
}

/* the first time in [lo, hi] where the face gap changes sign (bisection to 1e-13 s) */
static double gap_root(const hpfc_chain *ch, const double *qa, const double *qda,
                       const double *cmd, double ta, double lo, double hi, double tau,
                       const double n[3], double h, double r)
{
    double q[7], glo;
    int it;
    seg_state(qa, qda, cmd, ta, lo, tau, q);
    glo = face_gap(ch, q, n, h, r);
    for (it = 0; it < 200 && hi - lo > 1e-13; ++it) {
        double mid = 0.5 * (lo + hi), g;
        seg_state(qa, qda, cmd, ta, mid, tau, q);
        g = face_gap(ch, q, n, h, r);
        if ((g < 0.0) == (glo < 0.0)) lo = mid;
        else hi = mid;
    }
    return 0.5 * (lo + hi);
}

static void test_root_onset_loss(void **st)
{
    /* the tool goes down through the surface at 10 mm/s, then back up: exactly one onset
     * and one loss, at the times the closed-form joint motion predicts */
    hpfc_chain ch;
    hpfc_pose tcp;
    hpfc_kin k;
    sim_scene sc;
    sim_plant p;
    sim_plant_state s;
    sim_cvode_info in;
    double down[7] = {0}, up[7], n[3] = {0, 0, 1}, h, q1[7], qd1[7], t_on, t_off;
    int on, off, j, jbest = 0;
    (void)st;
    sawyer(&ch, &tcp);
    sim_scene_default(&sc, &tcp);
    sc.target.center[2] -= 0.003;
    h = sc.target.center[2] + 0.5 * sc.target.size[2];
    assert_int_equal(hpfc_kin_eval(&ch, Q0, &k), HPFC_OK);
    for (j = 0; j < 7; ++j)
        if (fabs(k.J[2][j]) > fabs(k.J[2][jbest])) jbest = j;
    down[jbest] = -0.010 / k.J[2][jbest];
    for (j = 0; j < 7; ++j) up[j] = -down[j];
    make(&p, &sc, &ch);
    run(&p, down, 300);
    assert_int_equal(p.read(&p, &s), 0);
    assert_int_equal(sim_plant_cvode_events(&p, &on, &off), 0);
    assert_int_equal(on, 1);
    assert_int_equal(off, 0);
    assert_int_equal(s.target_contact, 1);
    assert_int_equal(sim_plant_cvode_info(&p, &in), 0);
    t_on = gap_root(&ch, Q0, ZERO7, down, 0.0, 0.0, 0.3, sc.servo_tau, n, h, sc.tool_radius);
    for (j = 0; j < 7; ++j) {
        q1[j] = s.q[j];
        qd1[j] = s.qd[j];
    }
    run(&p, up, 400);
    assert_int_equal(p.read(&p, &s), 0);
    assert_int_equal(sim_plant_cvode_events(&p, &on, &off), 0);
    assert_int_equal(on, 1);
    assert_int_equal(off, 1);
    assert_int_equal(s.target_contact, 0);
    assert_int_equal(sim_plant_cvode_info(&p, &in), 0);
    /* from the plant's state at 0.3 s (its own error there is ~1e-9 rad) */
    t_off = gap_root(&ch, q1, qd1, up, 0.3, 0.3, 0.7, sc.servo_tau, n, h, sc.tool_radius);
    print_message("root finding: onset at %.9f s (predicted %.9f, err %.2g s), loss at %.9f s "
                  "(predicted %.9f, err %.2g s); %ld roots, %ld CVODE steps, %ld reinits\n",
                  in.t_last_onset, t_on, in.t_last_onset - t_on, in.t_last_loss, t_off,
                  in.t_last_loss - t_off, in.roots, in.steps, in.reinits);
    assert_true(fabs(in.t_last_onset - t_on) < 1e-6);
    assert_true(fabs(in.t_last_loss - t_off) < 1e-6);
    assert_int_equal(in.roots, 2);
    p.destroy(&p);
}

/* An obstacle box beside the tool, its -x face gap0 from the tool's farthest +x point. */
static void obstacle_scene(sim_scene *sc, const hpfc_pose *tcp, double gap0)
{
    double a[3], c[3], ext;
    int i;
    sim_scene_default(sc, tcp);
    sc->target.t_on = 1e300;
    sc->tool_mass = 0.0;
    sc->nobst = 1;
    sc->obst[0] = sc->target;
    sc->obst[0].t_on = -1e300;
    sc->obst[0].t_off = 1e300;
    sc->obst[0].k = 5000.0;
    sc->obst[0].d = 20.0;
    sc->obst[0].size[0] = 0.05;
    sc->obst[0].size[1] = 0.10;
    sc->obst[0].size[2] = 0.05;
    col(tcp, 2, a);
    for (i = 0; i < 3; ++i) c[i] = tcp->p[i] - 0.5 * sc->tool_length * a[i];
    /* support of the cylinder along +x: h |a_x| + r sqrt(1 - a_x^2) */
    ext = 0.5 * sc->tool_length * fabs(a[0]) + sc->tool_radius * sqrt(1.0 - a[0] * a[0]);
    sc->obst[0].center[0] = c[0] + ext + gap0 + 0.5 * sc->obst[0].size[0];
    sc->obst[0].center[1] = c[1];
    sc->obst[0].center[2] = c[2];
    sc->obst[0].rpy[0] = sc->obst[0].rpy[1] = sc->obst[0].rpy[2] = 0.0;
}

static void test_obstacle_appears(void **st)
{
    /* an obstacle switched on at 50 ms already 1 mm into the tool's side, off at 120 ms */
    hpfc_chain ch;
    hpfc_pose tcp;
    sim_scene sc;
    sim_plant p;
    sim_plant_state s;
    sim_cvode_contact c;
    sim_cvode_info in;
    (void)st;
    sawyer(&ch, &tcp);
    obstacle_scene(&sc, &tcp, -0.001);
    sc.obst[0].t_on = 0.05;
    sc.obst[0].t_off = 0.12;
    make(&p, &sc, &ch);
    run(&p, ZERO7, 40);
    assert_int_equal(p.read(&p, &s), 0);
    assert_int_equal(s.obstacle_contact, 0);
    run(&p, ZERO7, 20);
    assert_int_equal(p.read(&p, &s), 0);
    assert_int_equal(sim_plant_cvode_contact(&p, 1, &c), 0);
    assert_int_equal(s.obstacle_contact, 1);
    assert_int_equal(s.target_contact, 0);
    assert_int_equal(c.face_model, 0);
    assert_true(fabs(c.depth - 0.001) < 1e-9);
    assert_true(fabs(c.normal[0] + 1.0) < 1e-9);   /* pushes the tool towards -x */
    assert_true(fabs(c.Fn - sc.obst[0].k * 0.001) < 1e-6 * sc.obst[0].k * 0.001);
    /* the load on the sensor: the obstacle pushes the tool, the wrench is non-zero */
    assert_true(fabs(s.wrench_s[0]) + fabs(s.wrench_s[1]) > 4.0);
    run(&p, ZERO7, 100);
    assert_int_equal(p.read(&p, &s), 0);
    assert_int_equal(s.obstacle_contact, 0);
    assert_int_equal(sim_plant_cvode_info(&p, &in), 0);
    print_message("obstacle on/off: onset at %.6f s, loss at %.6f s, depth %.9f mm, "
                  "Fn %.6f N\n", in.t_last_onset, in.t_last_loss, c.depth * 1e3, c.Fn);
    assert_int_equal(in.onsets, 1);
    assert_int_equal(in.losses, 1);
    assert_int_equal(in.body_onsets[1], 1);
    assert_true(in.t_last_onset == 0.05);
    assert_true(in.t_last_loss == 0.12);
    p.destroy(&p);
}

static void test_obstacle_moves_in(void **st)
{
    /* an obstacle 0.7 mm away moves 2 mm towards the tool on a cosine ramp over 0.2 s:
     * onset where the ramp has covered 0.7 mm; then Fn = k depth + d depth rate */
    hpfc_chain ch;
    hpfc_pose tcp;
    sim_scene sc;
    sim_plant p;
    sim_cvode_contact c;
    sim_cvode_info in;
    const double g0 = 0.0007, X = 0.002, Tr = 0.2;
    double key[6] = {-X, 0, 0, 0, 0, 0}, t_pred, t, sft, ds, Fexp;
    (void)st;
    sawyer(&ch, &tcp);
    obstacle_scene(&sc, &tcp, g0);
    assert_int_equal(sim_motion_add(&sc.obst[0].motion, Tr, key), 0);
    make(&p, &sc, &ch);
    run(&p, ZERO7, 150);
    assert_int_equal(sim_plant_cvode_info(&p, &in), 0);
    t_pred = Tr / PI * acos(1.0 - 2.0 * g0 / X);
    assert_int_equal(in.onsets, 1);
    assert_int_equal(sim_plant_cvode_contact(&p, 1, &c), 0);
    t = 0.15;
    sft = 0.5 * X * (1.0 - cos(PI * t / Tr));
    ds = 0.5 * X * PI / Tr * sin(PI * t / Tr);
    Fexp = sc.obst[0].k * (sft - g0) + sc.obst[0].d * ds;
    print_message("obstacle moving in: onset at %.9f s (predicted %.9f, err %.2g s); at "
                  "%.2f s depth %.6f mm (exact %.6f), Fn %.5f N vs k depth + d rate %.5f N "
                  "(err %.2g)\n", in.t_last_onset, t_pred, in.t_last_onset - t_pred, t,
                  c.depth * 1e3, (sft - g0) * 1e3, c.Fn, Fexp, c.Fn / Fexp - 1.0);
    assert_true(fabs(in.t_last_onset - t_pred) < 1e-6);
    assert_true(fabs(c.depth - (sft - g0)) < 1e-9);
    assert_true(fabs(c.Fn - Fexp) < 0.01 * Fexp);
    p.destroy(&p);
}

static void test_face_damping(void **st)
{
    /* (a) the target rises along its normal into the tool on a cosine ramp:
     *     Fn = k (depth0 + s) + d s'; (b) it rolls about tool x (k_rot = 0, d_rot large):
     *     the torque about tool x is d_rot times the roll rate */
    hpfc_chain ch;
    hpfc_pose tcp;
    sim_scene sc;
    sim_plant p;
    sim_plant_state s;
    sim_cvode_contact c;
    const double Tr = 0.2, X = 0.001, t = 0.1, Phi = 0.02;
    double key[6] = {0, 0, 0, 0, 0, 0}, xt[3], F[3], T[3], sft, ds, Fexp, Texp;
    int i;
    (void)st;
    sawyer(&ch, &tcp);
    aligned_scene(&sc, &tcp, 0.002, 0.0);
    {
        /* along the surface normal: from the box centre towards the TCP */
        double nrm = 0.0;
        for (i = 0; i < 3; ++i) {
            key[i] = tcp.p[i] - sc.target.center[i];
            nrm += key[i] * key[i];
        }
        for (i = 0; i < 3; ++i) key[i] *= X / sqrt(nrm);
    }
    assert_int_equal(sim_motion_add(&sc.target.motion, Tr, key), 0);
    make(&p, &sc, &ch);
    run(&p, ZERO7, 100);
    assert_int_equal(sim_plant_cvode_contact(&p, 0, &c), 0);
    sft = 0.5 * X * (1.0 - cos(PI * t / Tr));
    ds = 0.5 * X * PI / Tr * sin(PI * t / Tr);
    Fexp = sc.target.k * (0.002 + sft) + sc.target.d * ds;
    print_message("face damping: Fn %.6f N vs k depth + d rate %.6f N (err %.2g)\n", c.Fn, Fexp,
                  c.Fn / Fexp - 1.0);
    assert_true(fabs(c.Fn - Fexp) < 1e-3 * Fexp);
    p.destroy(&p);

    aligned_scene(&sc, &tcp, 0.002, 0.0);
    sc.target.k_rot = 0.0;
    sc.target.d_rot = 0.1;
    col(&tcp, 0, xt);
    for (i = 0; i < 6; ++i) key[i] = i < 3 ? 0.0 : Phi * xt[i - 3];
    assert_int_equal(sim_motion_add(&sc.target.motion, Tr, key), 0);
    make(&p, &sc, &ch);
    run(&p, ZERO7, 100);
    assert_int_equal(p.read(&p, &s), 0);
    tcp_wrench_from_sensor(&ch, &s, F, T);
    Texp = sc.target.d_rot * 0.5 * Phi * PI / Tr * sin(PI * t / Tr);
    print_message("rotational damping: torque about tool x %.6f N m vs d_rot * rate %.6f "
                  "(err %.2g)\n", T[0], Texp, T[0] / Texp - 1.0);
    assert_true(fabs(T[0] - Texp) < 0.02 * Texp);
    p.destroy(&p);
}

/* Independent oracle for the edge test: the overlap of the tool (cylinder) and a box
 * along unit u, and its minimum over the sphere by pattern search (for convex bodies
 * the penetration depth is the minimum over all directions). */
typedef struct {
    double bc[3], bR[3][3], be[3], tc[3], ta[3], r, h;
} pair_geo;

static double pair_overlap(const pair_geo *g, const double u[3])
{
    double hb = dot3(g->bc, u), au = dot3(g->ta, u);
    int i;
    for (i = 0; i < 3; ++i)
        hb += g->be[i] * fabs(g->bR[0][i] * u[0] + g->bR[1][i] * u[1] + g->bR[2][i] * u[2]);
    return hb - dot3(g->tc, u) + g->h * fabs(au) + g->r * sqrt(fmax(0.0, 1.0 - au * au));
}

static double min_overlap(const pair_geo *g, double dir[3])
{
    double best = 1e300, bt = 0.0, bp = 0.0, step;
    int i, j;
    for (i = 0; i <= 180; ++i)
        for (j = 0; j < 360; ++j) {
            double th = i * PI / 180.0, ph = j * PI / 180.0;
            double u[3] = {sin(th) * cos(ph), sin(th) * sin(ph), cos(th)}, o = pair_overlap(g, u);
            if (o < best) {
                best = o;
                bt = th;
                bp = ph;
            }
        }
    for (step = PI / 180.0; step > 1e-10; step *= 0.5) {
        int moved = 1;
        while (moved) {
            moved = 0;
            for (i = 0; i < 4; ++i) {
                double th = bt + (i == 0 ? step : i == 1 ? -step : 0.0);
                double ph = bp + (i == 2 ? step : i == 3 ? -step : 0.0);
                double u[3] = {sin(th) * cos(ph), sin(th) * sin(ph), cos(th)};
                double o = pair_overlap(g, u);
                if (o < best - 1e-15) {
                    best = o;
                    bt = th;
                    bp = ph;
                    moved = 1;
                }
            }
        }
    }
    dir[0] = sin(bt) * cos(bp);
    dir[1] = sin(bt) * sin(bp);
    dir[2] = cos(bt);
    return best;
}

static void test_edge_contact(void **st)
{
    /* a box turned 45 degrees about z presses a vertical edge 1 mm into the tool's side:
     * no face normal of either body is the contact normal, so this is libccd's case */
    hpfc_chain ch;
    hpfc_pose tcp, T;
    sim_scene sc;
    sim_plant p;
    sim_cvode_contact c;
    pair_geo g;
    double dir[3], pd;
    int i, j;
    (void)st;
    sawyer(&ch, &tcp);
    obstacle_scene(&sc, &tcp, 0.0);
    sc.obst[0].size[0] = sc.obst[0].size[1] = 0.04;
    sc.obst[0].rpy[2] = 0.25 * PI;
    /* nearest edge at the centre's -x, half a diagonal away; 1 mm into the radius */
    sc.obst[0].center[0] = tcp.p[0] - 0.5 * sc.tool_length * tcp.R[0][2] + sc.tool_radius
                           - 0.001 + 0.02 * sqrt(2.0);
    make(&p, &sc, &ch);
    assert_int_equal(sim_plant_cvode_contact(&p, 1, &c), 0);
    sim_body_pose(&sc.obst[0], 0.0, &T, NULL);
    for (i = 0; i < 3; ++i) {
        g.bc[i] = T.p[i];
        g.be[i] = 0.5 * sc.obst[0].size[i];
        g.ta[i] = tcp.R[i][2];
        g.tc[i] = tcp.p[i] - 0.5 * sc.tool_length * g.ta[i];
        for (j = 0; j < 3; ++j) g.bR[i][j] = T.R[i][j];
    }
    g.r = sc.tool_radius;
    g.h = 0.5 * sc.tool_length;
    pd = min_overlap(&g, dir);
    print_message("edge contact: depth %.6f mm vs brute force %.6f mm, normal (%.5f %.5f %.5f) "
                  "vs (%.5f %.5f %.5f), from libccd %d\n", c.depth * 1e3, pd * 1e3, c.normal[0],
                  c.normal[1], c.normal[2], dir[0], dir[1], dir[2], c.from_ccd);
    assert_int_equal(c.touching, 1);
    assert_int_equal(c.from_ccd, 1);
    {
        sim_cvode_info in;
        assert_int_equal(sim_plant_cvode_info(&p, &in), 0);
        assert_true(in.ccd_calls > 0);
    }
    assert_true(c.depth >= pd - 1e-12);
    assert_true(c.depth - pd < 0.01 * pd);
    /* both are the way to move the tool out of the box */
    assert_true(dot3(c.normal, dir) > 0.999);
    p.destroy(&p);

    /* 0.5 mm radially apart: the face normals do not separate the bodies, the gap comes
     * from libccd on the grown tool and must be a lower bound, close to the distance */
    sc.obst[0].center[0] += 0.0015;
    g.bc[0] += 0.0015;
    make(&p, &sc, &ch);
    assert_int_equal(sim_plant_cvode_contact(&p, 1, &c), 0);
    pd = -min_overlap(&g, dir);
    print_message("edge gap: root function %.6f mm vs distance %.6f mm\n", c.gap * 1e3, pd * 1e3);
    assert_int_equal(c.touching, 0);
    assert_true(c.gap <= pd + 1e-12);
    assert_true(c.gap > 0.95 * pd);
    p.destroy(&p);
}

static void test_face_contact_no_libccd(void **st)
{
    /* the tool face 2 mm into the default target's top face, as in test_contact_depth:
     * the deepest tool point lies deep in the box, so the face axis is the penetration
     * depth (the brute-force minimum of the overlap over the sphere, to 1e-9 m) and no
     * libccd query is made, at creation or in any root evaluation (docs/sim-cvode.md,
     * "What the plant does", step 2) */
    hpfc_chain ch;
    hpfc_pose tcp, T;
    sim_scene sc;
    sim_plant p;
    sim_cvode_contact c;
    sim_cvode_info in;
    pair_geo g;
    hpfc_kin k;
    sim_plant_state s;
    double dir[3], pd;
    int i, j;
    (void)st;
    sawyer(&ch, &tcp);
    sim_scene_default(&sc, &tcp);
    sc.target.center[2] += 0.002;
    make(&p, &sc, &ch);
    run(&p, ZERO7, 10);
    assert_int_equal(p.read(&p, &s), 0);
    assert_int_equal(sim_plant_cvode_contact(&p, 0, &c), 0);
    assert_int_equal(sim_plant_cvode_info(&p, &in), 0);
    assert_int_equal(hpfc_kin_eval(&ch, s.q, &k), HPFC_OK);
    sim_body_pose(&sc.target, s.t, &T, NULL);
    for (i = 0; i < 3; ++i) {
        g.bc[i] = T.p[i];
        g.be[i] = 0.5 * sc.target.size[i];
        g.ta[i] = k.tcp.R[i][2];
        g.tc[i] = k.tcp.p[i] - 0.5 * sc.tool_length * g.ta[i];
        for (j = 0; j < 3; ++j) g.bR[i][j] = T.R[i][j];
    }
    g.r = sc.tool_radius;
    g.h = 0.5 * sc.tool_length;
    pd = min_overlap(&g, dir);
    print_message("face contact: depth %.9f mm vs brute force %.9f mm, %ld libccd queries in "
                  "%ld root evaluations\n", c.depth * 1e3, pd * 1e3, in.ccd_calls, in.g_evals);
    assert_int_equal(c.touching, 1);
    assert_int_equal(c.from_ccd, 0);
    assert_true(c.depth >= pd - 1e-12);
    assert_true(c.depth - pd < 1e-9);
    assert_true(in.g_evals > 0);
    assert_int_equal(in.ccd_calls, 0);
    p.destroy(&p);
}

static void test_nan_command(void **st)
{
    hpfc_chain ch;
    hpfc_pose tcp;
    sim_scene sc;
    sim_plant p, other;
    sim_plant_state s;
    double cmd[7] = {0, 0, 0, NAN, 0, 0, 0};
    (void)st;
    sawyer(&ch, &tcp);
    sim_scene_default(&sc, &tcp);
    make(&p, &sc, &ch);
    run(&p, ZERO7, 3);
    assert_int_equal(p.step(&p, cmd, DT), -1);
    assert_non_null(strstr(p.err, "qd_cmd[3]"));
    cmd[3] = INFINITY;
    assert_int_equal(p.step(&p, cmd, DT), -1);
    assert_int_equal(p.step(&p, ZERO7, NAN), -1);
    assert_int_equal(p.step(&p, ZERO7, 0.0), -1);
    assert_int_equal(p.read(&p, &s), 0);
    assert_true(fabs(s.t - 3 * DT) < 1e-15);
    /* the extras refuse a plant that is not theirs */
    memset(&other, 0, sizeof other);
    assert_int_equal(sim_plant_cvode_events(&other, NULL, NULL), -1);
    p.destroy(&p);
    /* bad scenes are refused at creation */
    sc.servo_tau = 0.0;
    assert_int_equal(sim_plant_cvode_create(&p, &sc, &ch, Q0), -1);
    assert_true(strlen(p.err) > 0);
}

/* A busy run: disturbance, a moving obstacle, a varying command. */
static void busy_run(sim_plant_state *out, sim_cvode_info *info)
{
    hpfc_chain ch;
    hpfc_pose tcp;
    sim_scene sc;
    sim_plant p;
    double key[6] = {-0.003, 0, 0, 0, 0, 0}, cmd[7];
    int i, j;
    sawyer(&ch, &tcp);
    obstacle_scene(&sc, &tcp, 0.0005);
    sc.target.t_on = -1e300;
    sc.target.center[2] += 0.001;
    sc.dist_amp = 0.5;
    assert_int_equal(sim_motion_add(&sc.obst[0].motion, 0.3, key), 0);
    make(&p, &sc, &ch);
    for (i = 0; i < 400; ++i) {
        for (j = 0; j < 7; ++j) cmd[j] = 0.01 * sin(0.01 * i + j);
        run(&p, cmd, 1);
    }
    assert_int_equal(p.read(&p, out), 0);
    assert_int_equal(sim_plant_cvode_info(&p, info), 0);
    p.destroy(&p);
}

static void test_deterministic(void **st)
{
    sim_plant_state a, b;
    sim_cvode_info ia, ib;
    (void)st;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    busy_run(&a, &ia);
    busy_run(&b, &ib);
    assert_true(ia.onsets >= 1);
    assert_memory_equal(&a, &b, sizeof a);
    assert_int_equal(ia.steps, ib.steps);
    assert_int_equal(ia.onsets, ib.onsets);
    assert_int_equal(ia.losses, ib.losses);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_servo_step),
        cmocka_unit_test(test_servo_disturbance),
        cmocka_unit_test(test_contact_depth),
        cmocka_unit_test(test_sensor_load_weight),
        cmocka_unit_test(test_tilt_torque),
        cmocka_unit_test(test_partial_face_contact),
        cmocka_unit_test(test_friction),
        cmocka_unit_test(test_root_onset_loss),
        cmocka_unit_test(test_obstacle_appears),
        cmocka_unit_test(test_obstacle_moves_in),
        cmocka_unit_test(test_face_damping),
        cmocka_unit_test(test_edge_contact),
        cmocka_unit_test(test_face_contact_no_libccd),
        cmocka_unit_test(test_nan_command),
        cmocka_unit_test(test_deterministic),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
