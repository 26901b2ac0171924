// hpfc's control period written conventionally, for comparison only (never in the
// library): the paper's Table 1 (docs/method.md sec. 2) with hpfc's conventions, solved
// with Eigen 3 JacobiSVD pseudoinverses, explicit N_i = N_{i-1} (I - pinv(M_i) M_i),
// M_i = A_i N_{i-1}.
// The parts of hpfc_step that are not linear algebra are hpfc's own functions here, as
// the kinematics are: the contact mode machine, the joint-limit rows and the velocity /
// acceleration limit scaling (the library's private src/contact_machine.h and
// src/limits_stage.h).
#ifndef HPFC_BENCH_CONV_HPP
#define HPFC_BENCH_CONV_HPP

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstring>

extern "C" {
#include "hpfc/hpfc.h"
}
#include "contact_machine.h"
#include "limits_stage.h"

namespace conv {

typedef Eigen::Matrix<double, 6, 1> Vec6;
typedef Eigen::Matrix<double, 7, 1> Vec7;
typedef Eigen::Matrix<double, 7, 7> Mat7;

// The tasks of one period (lines 9-14) as plain arrays, handed to a solver.
struct Tasks {
    int n, rows1, rows2;
    double A1[HPFC_MAT_MAX][HPFC_MAX_DOF], b1[HPFC_MAT_MAX];
    double A2[6][HPFC_MAX_DOF], b2[6];
    int comp2[6];                   // twist component of each level-2 row
    double b3[HPFC_MAX_DOF];
    unsigned limit_flags;           // HPFC_LIM_* of the joint-limit rows
    int jl;                         // joint-limit rows, the last of A1
    int rows1b;                     // rows after rows1 solved as a second stage of level 1
};

// Level 2's damping (docs/method.md sec. 2.8): lambda^2 from the smallest kept singular
// value, 0 above dls_eps; each kept gain 1/s becomes s / (s^2 + lambda^2).
inline double dls_lambda2(double s_min, double eps, double lam)
{
    if (!(lam > 0.0) || !(s_min < eps)) return 0.0;
    const double q = s_min / eps;
    return lam * lam * (1.0 - q * q);
}

// Rotation vector of R, as the conventional code gets it: through Eigen's AngleAxis.
inline Eigen::Vector3d rotvec(const Eigen::Matrix3d &R)
{
    const Eigen::AngleAxisd aa(R);
    return aa.angle() * aa.axis();
}

const double kPi = 3.14159265358979323846;

inline double sgn(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

// The scalar part of the period, shared by both variants: input checks, filter,
// backward differences, constraint functions, commutation terms, the task matrices.
// Matrix types differ only in the solvers below, where Eigen spends its time.
class Period {
public:
    Period(const hpfc_chain &chain, const hpfc_params &p) : chain_(chain), p_(p) { reset(); }

    void reset()
    {
        started_ = false;
        F_filt_.setZero();
        ref_hist_ = 0;
        p_prev_.setZero();
        R_prev_.setIdentity();
        dref_prev_.setZero();
        st_int_[0] = st_int_[1] = st_int_[2] = 0.0;
        std::memset(&contact_, 0, sizeof contact_);
    }

    const hpfc_kin &kin() const { return kin_; }
    const hpfc_chain &chain() const { return chain_; }

    // Lines 1-14 and 21. HPFC_OK: t holds the tasks and the state has advanced.
    hpfc_status tasks(const hpfc_input &in, Tasks &t)
    {
        const int n = chain_.n;
        hpfc_status st = check(in);
        if (st != HPFC_OK) return st;
        // Lines 2-3: kinematics by hpfc, identical for all three implementations.
        st = hpfc_kin_eval(&chain_, in.q, &kin_);
        if (st != HPFC_OK) return st;

        // Line 1 and 6: first-order filter, exact discretisation, and its difference.
        const Eigen::Map<const Vec6> w(in.wrench);
        Vec6 F = w, dF = Vec6::Zero();
        if (started_) {
            double a = 1.0;
            if (p_.wc_hz > 0.0 && in.dt > 0.0) a = 1.0 - std::exp(-2.0 * kPi * p_.wc_hz * in.dt);
            F = F_filt_ + a * (w - F_filt_);
            dF = (F - F_filt_) / in.dt;
        }

        // Lines 4-5.
        const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Rref(&in.ref.pose.R[0][0]);
        const Eigen::Map<const Eigen::Vector3d> pref(in.ref.pose.p);
        Vec6 dref = Vec6::Zero(), ddref = Vec6::Zero();
        if (in.ref.flags & HPFC_REF_HAS_TWIST) {
            dref = Eigen::Map<const Vec6>(in.ref.twist);
        } else if (ref_hist_ >= 1) {
            dref.head<3>() = (pref - p_prev_) / in.dt;
            dref.tail<3>() = rotvec(Rref * R_prev_.transpose()) / in.dt;
        }
        if (in.ref.flags & HPFC_REF_HAS_ACCEL) {
            ddref = Eigen::Map<const Vec6>(in.ref.accel);
        } else if (ref_hist_ >= 2 || (ref_hist_ >= 1 && (in.ref.flags & HPFC_REF_HAS_TWIST))) {
            ddref = (dref - dref_prev_) / in.dt;
        }

        // The contact mode machine decides what level 1 regulates; a touch restarts the
        // super-twisting integrals.
        hpfc_contact_in ci;
        ci.Fz = F(2);
        ci.tcp = &kin_.tcp;
        ci.ref = &in.ref.pose;
        ci.dt = in.dt;
        ci.first = !started_;
        const unsigned events = hpfc_contact_update(&contact_, &p_, &ci);
        const bool second_order = p_.eq_mode == HPFC_EQ_QUASI_CONTINUOUS ||
                                  p_.eq_mode == HPFC_EQ_TWISTING || p_.eq_mode == HPFC_EQ_SUPER_TWISTING;
        if (events & HPFC_EV_CONTACT) {
            st_int_[0] = st_int_[1] = st_int_[2] = 0.0;
            contact_.touch = second_order ? 1 : 0;
        }
        const bool contact = contact_.mode == HPFC_MODE_CONTACT;

        // Lines 7-10: level 1 (torque constraints in N mm, as hpfc).
        const double ts = p_.torque_scale;
        const double sigma[3] = {F(2) - p_.Fz_ref, ts * F(3), ts * F(4)};
        const double dsigma[3] = {dF(2), ts * dF(3), ts * dF(4)};
        double s_eq[3] = {0.0, 0.0, 0.0};
        // From the touch until Fz is within K_ss of its reference the second-order
        // variants brake with tanh (docs/contact.md).
        if (contact_.touch && (!contact || sigma[0] >= -p_.K_ss[0])) contact_.touch = 0;
        for (int i = 0; i < 3; ++i) {
            const double phi = sigma[i] + p_.K_eq[i] * dsigma[i];
            if (!contact) continue;
            if (contact_.touch) {
                s_eq[i] = std::tanh(phi / p_.K_ss[i]);
                continue;
            }
            if (p_.eq_mode == HPFC_EQ_SUPER_TWISTING) {
                double z = st_int_[i] + sgn(phi) * in.dt;
                if (p_.st_int_max > 0.0) z = std::min(std::max(z, -p_.st_int_max), p_.st_int_max);
                st_int_[i] = z;
            }
            switch (p_.eq_mode) {
            case HPFC_EQ_SIGN: s_eq[i] = sgn(phi); break;
            case HPFC_EQ_TANH: s_eq[i] = std::tanh(phi / p_.K_ss[i]); break;
            case HPFC_EQ_QUASI_CONTINUOUS:
                s_eq[i] = sgn(dsigma[i] + p_.K_qc[i] * std::sqrt(std::fabs(sigma[i])) * sgn(sigma[i]));
                break;
            case HPFC_EQ_TWISTING: s_eq[i] = sgn(dsigma[i]) + p_.K_t * sgn(sigma[i]); break;
            case HPFC_EQ_SUPER_TWISTING:
                s_eq[i] = std::min(std::sqrt(std::fabs(phi)), p_.st_sat) * sgn(phi) + p_.K_st[i] * st_int_[i];
                break;
            default: s_eq[i] = 0.0; break;
            }
        }
        const double Fxy = std::sqrt(F(0) * F(0) + F(1) * F(1));
        double hx = 0.0, hy = 0.0, dFxy = 0.0;
        if (Fxy > p_.Fxy_eps) {
            hx = F(0) / Fxy;
            hy = F(1) / Fxy;
            if (Fxy >= p_.in_rate_floor) dFxy = hx * dF(0) + hy * dF(1);
        }
        const double phi_in = Fxy - p_.Fxy_max + p_.K_in * dFxy;
        const bool in_active = phi_in >= 0.0;
        double s_in = 0.0;
        if (in_active)
            s_in = p_.in_mode == HPFC_IN_TANHP ? std::tanh(phi_in / p_.K_sp) : 1.0;
        static const int jn_row[3] = {2, 3, 4};
        // The bias acceleration dJ/dt qd (bias_accel), by the kinematics all variants share.
        double bias[6] = {0, 0, 0, 0, 0, 0}, bias_n[6] = {0, 0, 0, 0, 0, 0};
        if (p_.bias_accel != 0.0) hpfc_kin_bias(&kin_, in.qd, bias, bias_n);
        t.n = n;
        t.rows1 = in_active ? 4 : 3;
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < n; ++j) t.A1[i][j] = p_.K_eq[i] * kin_.Jn[jn_row[i]][j];
            t.b1[i] = -(p_.W_eq[i] / p_.Ks_eq[i]) * s_eq[i] * p_.u_plus;
        }
        if (!contact) {
            // Out of contact the same rows regulate the tool-z speed and hold the
            // orientation (hpfc_contact_targets).
            double v_z = 0.0, w_xy[2] = {0.0, 0.0}, acc[3];
            for (int j = 0; j < n; ++j) {
                v_z += kin_.Jn[2][j] * in.qd[j];
                w_xy[0] += kin_.Jn[3][j] * in.qd[j];
                w_xy[1] += kin_.Jn[4][j] * in.qd[j];
            }
            hpfc_contact_targets(&contact_, &p_, &ci, v_z, w_xy, acc);
            for (int i = 0; i < 3; ++i) t.b1[i] = p_.K_eq[i] * (acc[i] - bias_n[jn_row[i]]);
        }
        if (in_active) {
            for (int j = 0; j < n; ++j) t.A1[3][j] = p_.K_in * (hx * kin_.Jn[0][j] + hy * kin_.Jn[1][j]);
            t.b1[3] = -(p_.W_in / p_.Ks_xy) * s_in * p_.u_plus;
        }
        // Joint-limit rows (hpfc_jl_rows appends them to an hpfc_mat).
        {
            hpfc_mat A;
            unsigned mask = 0;
            const int cap = n < HPFC_MAT_MAX ? n : HPFC_MAT_MAX;
            A.rows = t.rows1;
            A.cols = n;
            t.limit_flags = 0;
            const int jl = hpfc_jl_rows(&chain_, &p_, in.q, in.qd, cap - t.rows1, &A, t.b1,
                                        t.rows1, &mask, &t.limit_flags);
            for (int i = t.rows1; i < t.rows1 + jl; ++i)
                for (int j = 0; j < n; ++j) t.A1[i][j] = A.a[i][j];
            t.rows1 += jl;
            t.jl = jl;
            t.rows1b = 0;
        }

        // Lines 11-12: level 2 on the selected components, errors saturated.
        const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Rt(&kin_.tcp.R[0][0]);
        Vec6 e;
        e.head<3>() = pref - Eigen::Map<const Eigen::Vector3d>(kin_.tcp.p);
        e.tail<3>() = rotvec(Rref * Rt.transpose());
        if (p_.e_pos_max > 0.0 && e.head<3>().norm() > p_.e_pos_max)
            e.head<3>() *= p_.e_pos_max / e.head<3>().norm();
        if (p_.e_rot_max > 0.0 && e.tail<3>().norm() > p_.e_rot_max)
            e.tail<3>() *= p_.e_rot_max / e.tail<3>().norm();
        t.rows2 = 0;
        for (int i = 0; i < 6; ++i) {
            if (!(p_.track_mask & (1u << i))) continue;
            double v = 0.0;
            for (int j = 0; j < n; ++j) v += kin_.J[i][j] * in.qd[j];
            const double de = dref(i) - v;
            for (int j = 0; j < n; ++j) t.A2[t.rows2][j] = kin_.J[i][j];
            t.comp2[t.rows2] = i;
            t.b2[t.rows2] = ddref(i) - bias[i] + p_.K_Tv * de + p_.K_Tp * e(i) +
                            p_.u_plus_T * sgn(de + (p_.K_Tp / p_.K_Tv) * e(i));
            ++t.rows2;
        }
        // Lines 13-14.
        for (int j = 0; j < n; ++j) t.b3[j] = -p_.K_3v * in.qd[j] + p_.K_3p * (p_.q0[j] - in.q[j]);

        // Line 21 (before the solve, as hpfc: a rank loss still advances the state).
        F_filt_ = F;
        p_prev_ = pref;
        R_prev_ = Rref;
        dref_prev_ = dref;
        if (ref_hist_ < 2) ++ref_hist_;
        started_ = true;
        return HPFC_OK;
    }

private:
    // The checks of hpfc_step, so that both answer every input alike.
    hpfc_status check(const hpfc_input &in) const
    {
        const int n = chain_.n;
        for (int i = 0; i < n; ++i)
            if (!std::isfinite(in.q[i]) || !std::isfinite(in.qd[i])) return HPFC_E_NONFINITE;
        for (int i = 0; i < 6; ++i)
            if (!std::isfinite(in.wrench[i])) return HPFC_E_NONFINITE;
        if (!std::isfinite(in.dt)) return HPFC_E_NONFINITE;
        for (int i = 0; i < 3; ++i) {
            if (!std::isfinite(in.ref.pose.p[i])) return HPFC_E_NONFINITE;
            for (int j = 0; j < 3; ++j)
                if (!std::isfinite(in.ref.pose.R[i][j])) return HPFC_E_NONFINITE;
        }
        for (int i = 0; i < 6; ++i) {
            if ((in.ref.flags & HPFC_REF_HAS_TWIST) && !std::isfinite(in.ref.twist[i])) return HPFC_E_NONFINITE;
            if ((in.ref.flags & HPFC_REF_HAS_ACCEL) && !std::isfinite(in.ref.accel[i])) return HPFC_E_NONFINITE;
        }
        if (in.dt < p_.dt_min_ratio * p_.Ts || in.dt > p_.dt_max_ratio * p_.Ts) return HPFC_E_RANGE;
        for (int i = 0; i < n; ++i) {
            const hpfc_joint &jt = chain_.joint[i];
            if (in.q[i] < jt.lower - p_.q_margin || in.q[i] > jt.upper + p_.q_margin) return HPFC_E_RANGE;
            if (std::fabs(in.qd[i]) > p_.qd_ratio * jt.vel_max) return HPFC_E_RANGE;
        }
        const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(&in.ref.pose.R[0][0]);
        if (((R.transpose() * R) - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6)
            return HPFC_E_RANGE;
        return HPFC_OK;
    }

    hpfc_chain chain_;
    hpfc_params p_;
    hpfc_kin kin_;
    bool started_;
    Vec6 F_filt_;
    int ref_hist_;
    Eigen::Vector3d p_prev_;
    Eigen::Matrix3d R_prev_;
    Vec6 dref_prev_;
    double st_int_[3];
    hpfc_contact_state contact_;
};

// ---------------------------------------------------------------- dynamic-size solver

// The pseudoinverse as it is usually written with Eigen (the well-known select()
// snippet), with hpfc's truncation rule s_i > max(rtol s_0, atol).
// With eps and lam (level 2) the damped pseudoinverse, and in *P0 the undamped one from
// the same SVD: the projector comes from P0, as hpfc's null space is the undamped one.
inline Eigen::MatrixXd pinv_dyn(const Eigen::MatrixXd &M, double rtol, double atol, int &rank,
                                double eps = 0.0, double lam = 0.0, Eigen::MatrixXd *P0 = nullptr)
{
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd &s = svd.singularValues();
    const double thr = std::max(rtol * s(0), atol);
    rank = static_cast<int>((s.array() > thr).count());
    const double l2 = rank > 0 ? dls_lambda2(s(rank - 1), eps, lam) : 0.0;
    if (P0 != nullptr) {
        const Eigen::VectorXd s0 = (s.array() > thr).select(s.array().inverse(), 0.0);
        *P0 = svd.matrixV() * s0.asDiagonal() * svd.matrixU().transpose();
    }
    const Eigen::VectorXd sinv =
        (s.array() > thr).select(s.array() / (s.array().square() + l2), 0.0);
    return svd.matrixV() * sinv.asDiagonal() * svd.matrixU().transpose();
}

struct DynSolver {
    // Lines 15-19: each level's part of qdd in share[0..2]. Returns 1 on a level-1
    // rank loss.
    static int solve(const Tasks &t, const hpfc_params &p, double (*share)[HPFC_MAX_DOF])
    {
        using Eigen::MatrixXd;
        using Eigen::VectorXd;
        const int n = t.n;
        const MatrixXd I = MatrixXd::Identity(n, n);
        MatrixXd N = I;
        VectorXd qdd = VectorXd::Zero(n);
        int rank;
        MatrixXd A1(t.rows1, n);
        VectorXd b1(t.rows1);
        for (int i = 0; i < t.rows1; ++i) {
            for (int j = 0; j < n; ++j) A1(i, j) = t.A1[i][j];
            b1(i) = t.b1[i];
        }
        MatrixXd M = A1 * N;
        MatrixXd P = pinv_dyn(M, p.pinv_rtol, p.pinv_atol, rank);
        if (rank < t.rows1) return 1;
        qdd += P * (b1 - A1 * qdd);
        N = N * (I - P * M);
        if (t.rows1b > 0) {
            MatrixXd B(t.rows1b, n);
            VectorXd bb(t.rows1b);
            for (int i = 0; i < t.rows1b; ++i) {
                for (int j = 0; j < n; ++j) B(i, j) = t.A1[t.rows1 + i][j];
                bb(i) = t.b1[t.rows1 + i];
            }
            M = B * N;
            P = pinv_dyn(M, p.pinv_rtol, p.pinv_atol, rank);
            if (rank < t.rows1b) return 1;
            qdd += P * (bb - B * qdd);
            N = N * (I - P * M);
        }
        for (int j = 0; j < n; ++j) share[0][j] = qdd(j);
        if (t.rows2 > 0) {
            MatrixXd A2(t.rows2, n);
            VectorXd b2(t.rows2);
            for (int i = 0; i < t.rows2; ++i) {
                for (int j = 0; j < n; ++j) A2(i, j) = t.A2[i][j];
                b2(i) = t.b2[i];
            }
            M = A2 * N;
            MatrixXd P0;
            P = pinv_dyn(M, p.pinv_rtol, p.pinv_atol, rank, p.dls_eps, p.dls_lambda, &P0);
            qdd += P * (b2 - A2 * qdd);
            N = N * (I - P0 * M);
        }
        for (int j = 0; j < n; ++j) share[1][j] = qdd(j) - share[0][j];
        if (n > 6) {
            const MatrixXd A3 = MatrixXd::Identity(n, n);
            const VectorXd b3 = Eigen::Map<const VectorXd>(t.b3, n);
            M = A3 * N;
            P = pinv_dyn(M, p.pinv_rtol, p.pinv_atol, rank);
            const VectorXd d3 = P * (b3 - A3 * qdd);
            for (int j = 0; j < n; ++j) share[2][j] = d3(j);
        }
        return 0;
    }
};

// ---------------------------------------------------------------- fixed-size solver

// Fixed sizes need the row count at compile time: every level is a template on it and
// the run-time count picks the instance, so each SVD has exactly hpfc's size.
template <int R>
Eigen::Matrix<double, 7, R> pinv_fix(const Eigen::Matrix<double, R, 7> &M, double rtol, double atol,
                                     int &rank, double eps = 0.0, double lam = 0.0,
                                     Eigen::Matrix<double, 7, R> *P0 = nullptr)
{
    const int K = R < 7 ? R : 7;
    // Fixed-size matrices cannot have thin U and V: full ones, as the docs say.
    Eigen::JacobiSVD<Eigen::Matrix<double, R, 7>> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix<double, K, 1> s = svd.singularValues();
    const double thr = std::max(rtol * s(0), atol);
    rank = static_cast<int>((s.array() > thr).count());
    const double l2 = rank > 0 ? dls_lambda2(s(rank - 1), eps, lam) : 0.0;
    if (P0 != nullptr) {
        const Eigen::Matrix<double, K, 1> s0 = (s.array() > thr).select(s.array().inverse(), 0.0);
        *P0 = svd.matrixV().template leftCols<K>() * s0.asDiagonal() *
              svd.matrixU().template leftCols<K>().transpose();
    }
    const Eigen::Matrix<double, K, 1> sinv =
        (s.array() > thr).select(s.array() / (s.array().square() + l2), 0.0);
    return svd.matrixV().template leftCols<K>() * sinv.asDiagonal() *
           svd.matrixU().template leftCols<K>().transpose();
}

template <int R>
int level_fix(const double (*Ar)[HPFC_MAX_DOF], const double *br, const hpfc_params &p, Mat7 &N,
              Vec7 &qdd, bool damped = false)
{
    Eigen::Matrix<double, R, 7> A;
    Eigen::Matrix<double, R, 1> b;
    for (int i = 0; i < R; ++i) {
        for (int j = 0; j < 7; ++j) A(i, j) = Ar[i][j];
        b(i) = br[i];
    }
    const Eigen::Matrix<double, R, 7> M = A * N;
    int rank;
    Eigen::Matrix<double, 7, R> P0;
    const Eigen::Matrix<double, 7, R> P =
        damped ? pinv_fix<R>(M, p.pinv_rtol, p.pinv_atol, rank, p.dls_eps, p.dls_lambda, &P0)
               : pinv_fix<R>(M, p.pinv_rtol, p.pinv_atol, rank);
    qdd += P * (b - A * qdd);
    N = N * (Mat7::Identity() - (damped ? P0 : P) * M);
    return rank;
}

inline int level_fix_rows(int rows, const double (*Ar)[HPFC_MAX_DOF], const double *br,
                          const hpfc_params &p, Mat7 &N, Vec7 &qdd, bool damped = false)
{
    switch (rows) {
    case 1: return level_fix<1>(Ar, br, p, N, qdd, damped);
    case 2: return level_fix<2>(Ar, br, p, N, qdd, damped);
    case 3: return level_fix<3>(Ar, br, p, N, qdd, damped);
    case 4: return level_fix<4>(Ar, br, p, N, qdd, damped);
    case 5: return level_fix<5>(Ar, br, p, N, qdd, damped);
    case 6: return level_fix<6>(Ar, br, p, N, qdd, damped);
    default: return level_fix<7>(Ar, br, p, N, qdd, damped); // joint-limit rows: up to n

    }
}

// Level 3 (A_3 = I): its part pinv(N_2) (b_3 - qdd) by a full 7 x 7 SVD.
inline void level3_fix(const Tasks &t, const hpfc_params &p, const Mat7 &N, const Vec7 &qdd,
                       double *share)
{
    const Mat7 A3 = Mat7::Identity();
    const Vec7 b3 = Eigen::Map<const Vec7>(t.b3);
    const Mat7 M = A3 * N;
    int rank;
    const Mat7 P = pinv_fix<7>(M, p.pinv_rtol, p.pinv_atol, rank);
    const Vec7 d3 = P * (b3 - A3 * qdd);
    for (int j = 0; j < 7; ++j) share[j] = d3(j);
}

struct FixSolver {
    static int solve(const Tasks &t, const hpfc_params &p, double (*share)[HPFC_MAX_DOF])
    {
        if (t.n != 7) return 2; // this variant is written for 7 joints
        Mat7 N = Mat7::Identity();
        Vec7 qdd = Vec7::Zero();
        const int rank1 = level_fix_rows(t.rows1, t.A1, t.b1, p, N, qdd);
        if (rank1 < t.rows1) return 1;
        if (t.rows1b > 0 &&
            level_fix_rows(t.rows1b, &t.A1[t.rows1], &t.b1[t.rows1], p, N, qdd) < t.rows1b)
            return 1;
        for (int j = 0; j < 7; ++j) share[0][j] = qdd(j);
        if (t.rows2 > 0) (void)level_fix_rows(t.rows2, t.A2, t.b2, p, N, qdd, true);
        for (int j = 0; j < 7; ++j) share[1][j] = qdd(j) - share[0][j];
        level3_fix(t, p, N, qdd, share[2]);
        return 0;
    }
};

// Fixed sizes as the paper writes the tasks: A_1 always 4 x n, its inequality row
// multiplied by pos(phi_in) (a zero row while inactive), A_2 = S J with S the 6 x 6
// diagonal selection of track_mask (zero rows for the untracked components), A_3 = I.
// One instance per level, no dispatch; the zero rows are truncated like round-off.
// Joint-limit rows (not in the paper) make A_1 taller: then its exact size.
struct PadSolver {
    static int solve(const Tasks &t, const hpfc_params &p, double (*share)[HPFC_MAX_DOF])
    {
        if (t.n != 7) return 2;
        double A1[HPFC_MAT_MAX][HPFC_MAX_DOF] = {{0.0}}, b1[HPFC_MAT_MAX] = {0.0};
        double A2[6][HPFC_MAX_DOF] = {{0.0}}, b2[6] = {0.0};
        for (int i = 0; i < t.rows1; ++i) {
            for (int j = 0; j < 7; ++j) A1[i][j] = t.A1[i][j];
            b1[i] = t.b1[i];
        }
        for (int i = 0; i < t.rows2; ++i) {
            for (int j = 0; j < 7; ++j) A2[t.comp2[i]][j] = t.A2[i][j];
            b2[t.comp2[i]] = t.b2[i];
        }
        Mat7 N = Mat7::Identity();
        Vec7 qdd = Vec7::Zero();
        const int rank1 = t.rows1 <= 4 ? level_fix<4>(A1, b1, p, N, qdd)
                                       : level_fix_rows(t.rows1, A1, b1, p, N, qdd);
        if (rank1 < t.rows1) return 1;
        if (t.rows1b > 0 &&
            level_fix_rows(t.rows1b, &t.A1[t.rows1], &t.b1[t.rows1], p, N, qdd) < t.rows1b)
            return 1;
        for (int j = 0; j < 7; ++j) share[0][j] = qdd(j);
        (void)level_fix<6>(A2, b2, p, N, qdd, true);
        for (int j = 0; j < 7; ++j) share[1][j] = qdd(j) - share[0][j];
        level3_fix(t, p, N, qdd, share[2]);
        return 0;
    }
};

// The release of the joint-limit rows (hpfc's solve_stage): the rows of joints at rest in
// their zones (A_r qd <= K_jl K_sj: slower than K_sj per second towards the limit) are left out and the levels solved; if that command
// moves each of those joints off its limit at least as fast as its row asks, the rows
// are released, else they are solved as a second stage of level 1.
template <class Solver>
int solve_release(Tasks &t, const hpfc_params &p, const double *qd,
                  double (*share)[HPFC_MAX_DOF])
{
    const int all = t.rows1, base = all - t.jl;
    auto dot = [&](int row, const double *x) {
        double a = 0.0;
        for (int j = 0; j < t.n; ++j) a += t.A1[row][j] * x[j];
        return a;
    };
    // the candidates to the end, in the order hpfc_step moves them
    int keep = all;
    for (int row = all - 1; row >= base; --row) {
        if (!(dot(row, qd) <= p.K_jl * p.K_sj)) continue;
        if (row != --keep) {
            for (int j = 0; j < t.n; ++j) std::swap(t.A1[row][j], t.A1[keep][j]);
            std::swap(t.b1[row], t.b1[keep]);
        }
    }
    if (keep == all) return Solver::solve(t, p, share);
    t.rows1 = keep;
    const int r = Solver::solve(t, p, share);
    t.rows1 = all;
    if (r != 0) return r;
    double qdd[HPFC_MAX_DOF];
    for (int j = 0; j < t.n; ++j) qdd[j] = share[0][j] + share[1][j] + share[2][j];
    bool met = true;
    for (int row = keep; row < all; ++row) met = met && dot(row, qdd) <= t.b1[row];
    if (met) return 0;
    // hpfc adds the judged rows to level 1 in the null space of the others
    t.rows1 = keep;
    t.rows1b = all - keep;
    const int r2 = Solver::solve(t, p, share);
    t.rows1 = all;
    t.rows1b = 0;
    return r2;
}

// One controller: the shared period and a solver; qdd is zero on every error.
template <class Solver>
class Ctrl {
public:
    Ctrl(const hpfc_chain &chain, const hpfc_params &p) : period_(chain, p), p_(p), n_(chain.n) {}
    void reset() { period_.reset(); }
    hpfc_status step(const hpfc_input &in, double *qdd)
    {
        double share[3][HPFC_MAX_DOF] = {{0.0}}, alpha[3];
        for (int j = 0; j < HPFC_MAX_DOF; ++j) qdd[j] = 0.0;
        hpfc_status st = period_.tasks(in, t_);
        if (st != HPFC_OK) return st;
        const int r = solve_release<Solver>(t_, p_, in.qd, share);
        if (r == 1) st = HPFC_E_RANK_LOSS;
        else if (r != 0) st = HPFC_E_DIM;
        if (st == HPFC_OK) {
            // Velocity and acceleration limits, the lowest level giving way first; level 1
            // that does not fit alone stops the operation (as hpfc_step).
            unsigned flags = t_.limit_flags;
            hpfc_limit_scale(&period_.chain(), &p_, in.qd, in.dt,
                             (const double(*)[HPFC_MAX_DOF])period_.kin().J,
                             (const double(*)[HPFC_MAX_DOF])share, qdd, alpha, &flags);
            if (flags & (HPFC_LIM_LEVEL1 | HPFC_LIM_TCP_LEVEL1)) st = HPFC_E_LIMIT;
        }
        if (st == HPFC_OK)
            for (int j = 0; j < n_; ++j)
                if (!std::isfinite(qdd[j])) st = HPFC_E_NONFINITE;
        if (st != HPFC_OK)
            for (int j = 0; j < HPFC_MAX_DOF; ++j) qdd[j] = 0.0;
        return st;
    }

private:
    Period period_;
    hpfc_params p_;
    int n_;
    Tasks t_;
};

} // namespace conv

#endif
