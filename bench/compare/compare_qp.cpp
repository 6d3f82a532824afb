// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
//
// Side-by-side cold-start comparison of cbf_teleop::solveQp() with DAQP, qpmad, eiquadprog
// (RtEiquadprog, fixed sizes), qpOASES (QProblem) and OSQP on the instances of
// bench/qp_instances.h.
//
//   compare_qp [--calls N] [--check_only] [--solvers a,b,...]
//
// Problem: minimise ||x - u||^2 s.t. A x <= b, 3 variables, n rows (identity Hessian).
// Every solver gets the same makeQpInstances(n, 4096, 20260101 + n) pool (the bench_qp pool); every
// call solves the next instance of the pool (fresh problem = cold start, nothing carried over).
//
// Conversions (precomputed per instance, outside the timed region: pure data layout / sign flips
// that a user would do when filling the solver's own input format directly):
//   ours       QpProblem as is.
//   DAQP       min 0.5 x'Hx + f'x, H = I (dense, row-major 3x3), f = -u; blower <= A x <= bupper
//   with
//              A row-major (n x 3), bupper = b, blower = -DAQP_INF (1e30); ms = 0 simple bounds.
//   qpmad      min 0.5 x'Hx + h'x, H = I (passed as its own Cholesky factor), h = -u;
//              Alb <= A x <= Aub, Aub = b, Alb = -inf. Fixed sizes SolverTemplate<double, 3, 0, n>.
//   eiquadprog min 0.5 x'Hx + g0'x, H = I, g0 = -u; CI x + ci0 >= 0 with CI = -A, ci0 = b;
//              RtEiquadprog<3, 0, n> (fixed sizes, no equalities).
//   qpOASES    min 0.5 x'Hx + g'x, H = I (dense), g = -u; lbA <= A x <= ubA, A row-major, ubA = b,
//              lbA = -qpOASES::INFTY (-1e20); no simple bounds (lb = ub = NULL).
//   OSQP       min 0.5 x'Px + q'x, P = I (CSC, upper triangle), q = -u; l <= A x <= u, A in CSC
//              (dense n x 3 pattern), u = b, l = -OSQP_INFTY.
// What each timed call contains is written at each adapter below and tabulated in README.md.
//
// Output (one line each, parsed by make_tables.py):
//   INFO  calls, timer calibration, OSQP version
//   CHECK n, solver: disagreements > 1e-6 with ours and with the known minimiser x* over all 4096
//         instances, the largest of each, the worst instance, the status counts
//   TIME  n, solver: single-call p50 / p90 / p99 / max over `calls` calls (bench/latency_timer.h,
//         the timer of bench_qp) and the batch mean (see meanNs)
//   TIMEM n, solver, m: the same percentiles over the instances with m active rows (calls/4 calls)
#include <benchmark/benchmark.h>

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "../latency_timer.h"
#include "../qp_instances.h"
#include "cbf_teleop/core/qp.h"

extern "C" {
#include "api.h"
#include "utils.h"
}
#include <qpOASES.hpp>

#include "eiquadprog/eiquadprog-rt.hpp"
#include "qpmad/solver.h"

#include "osqp.h"

using cbf_teleop::QpProblem;
using cbf_teleop::QpSolution;
using cbf_teleop::bench::Latency;
using cbf_teleop::bench::measureLatency;
using cbf_teleop::bench::QpInstance;
using cbf_teleop::bench::TimerCalibration;

namespace {

constexpr int kPoolSize = 4096;
constexpr std::uint64_t kPoolSeed = 20260101;  // as bench_qp.cpp: seed = kPoolSeed + rows
constexpr double kInf = std::numeric_limits<double>::infinity();

// ----- timing: single-call percentiles from bench/latency_timer.h, plus a batch mean ----------

// Google-Benchmark-style mean: back-to-back calls, no per-call serialisation, one clock pair per
// batch. Median of 3 batches of calls/3 calls each.
template <typename Solve>
double meanNs(int calls, Solve&& solve) {
  for (int k = 0; k < calls / 10; ++k) benchmark::DoNotOptimize(solve(k));
  double m[3];
  for (double& v : m) {
    const auto c0 = std::chrono::steady_clock::now();
    const int batch = calls / 3;
    for (int k = 0; k < batch; ++k) benchmark::DoNotOptimize(solve(k));
    const auto c1 = std::chrono::steady_clock::now();
    v = std::chrono::duration<double, std::nano>(c1 - c0).count() / batch;
  }
  std::sort(m, m + 3);
  return m[1];
}

// ----- per-instance data in each solver's convention (layout only) -----------------------------

struct Converted {
  int n = 0;
  double A_rm[cbf_teleop::kQpMaxRows * 3];     // row-major n x 3
  double negA_rm[cbf_teleop::kQpMaxRows * 3];  // -A row-major (eiquadprog CI)
  double A_csc[cbf_teleop::kQpMaxRows * 3];    // column-major = CSC values of the dense pattern
  double b[cbf_teleop::kQpMaxRows];
  double f[3];  // -u
};

Converted convert(const QpProblem& p) {
  Converted c;
  c.n = p.num_rows;
  for (int i = 0; i < p.num_rows; ++i) {
    const double a[3] = {p.ax[i], p.ay[i], p.az[i]};
    for (int j = 0; j < 3; ++j) {
      c.A_rm[3 * i + j] = a[j];
      c.negA_rm[3 * i + j] = -a[j];
      c.A_csc[j * p.num_rows + i] = a[j];
    }
    c.b[i] = p.b[i];
  }
  for (int j = 0; j < 3; ++j) c.f[j] = -p.target[j];
  return c;
}

const double kIdentity3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

// ----- adapters: solve(idx) returns a status code; x() the last solution ------------------------

struct Ours {
  const std::vector<QpInstance>* pool;
  QpSolution sol;
  static const char* name() { return "ours"; }
  int solve(int idx) {
    sol = cbf_teleop::solveQp((*pool)[idx].problem);
    return static_cast<int>(sol.status);
  }
  Eigen::Vector3d x() const { return sol.x; }
  static std::string statusName(int s) {
    return cbf_teleop::toString(static_cast<cbf_teleop::QpStatus>(s));
  }
};

std::string daqpStatus(int s) {
  switch (s) {
    case DAQP_EXIT_OPTIMAL:
      return "optimal";
    case DAQP_EXIT_SOFT_OPTIMAL:
      return "soft_optimal";
    case DAQP_EXIT_INFEASIBLE:
      return "infeasible";
    case DAQP_EXIT_CYCLE:
      return "cycle";
    case DAQP_EXIT_UNBOUNDED:
      return "unbounded";
    case DAQP_EXIT_ITERLIMIT:
      return "iterlimit";
    case DAQP_EXIT_NONCONVEX:
      return "nonconvex";
    case DAQP_EXIT_OVERDETERMINED_INITIAL:
      return "overdetermined_initial";
    default:
      return "exitflag_" + std::to_string(s);
  }
}

// Data common to both DAQP variants: H = I, blower = -DAQP_INF, A / f / bupper of instance idx.
struct DaqpBase {
  const std::vector<Converted>* conv;
  std::vector<double> lower;
  DAQPProblem qp;
  DAQPResult res;
  double xbuf[3];
  double H[9];
  void initProblem(const std::vector<Converted>* c, int n) {
    conv = c;
    lower.assign(n, -DAQP_INF);
    std::memcpy(H, kIdentity3, sizeof H);
    std::memset(&qp, 0, sizeof qp);  // also sense, break_points = NULL, nh = problem_type = 0
    qp.n = 3;
    qp.m = n;
    qp.ms = 0;
    qp.H = H;
    qp.blower = lower.data();
    setInstance(0);
    std::memset(&res, 0, sizeof res);
    res.x = xbuf;
    res.lam = nullptr;
  }
  void setInstance(int idx) {
    const Converted& c = (*conv)[idx];
    qp.A = const_cast<double*>(c.A_rm);
    qp.f = const_cast<double*>(c.f);
    qp.bupper = const_cast<double*>(c.b);
  }
  Eigen::Vector3d x() const { return Eigen::Vector3d(xbuf[0], xbuf[1], xbuf[2]); }
  static std::string statusName(int s) { return daqpStatus(s); }
};

// DAQP one-shot API: daqp_quadprog() = allocate workspace + form LDP (Cholesky of H, M = A R^-1,
// row normalisation, unconstrained check) + solve + free, every call.
struct DaqpQuadprog : DaqpBase {
  DAQPSettings settings;
  static const char* name() { return "daqp_quadprog"; }
  void init(const std::vector<Converted>* c, int n) {
    initProblem(c, n);
    daqp_default_settings(&settings);
  }
  int solve(int idx) {
    setInstance(idx);
    daqp_quadprog(&res, &qp, &settings);
    return res.exitflag;
  }
};

// DAQP with a workspace allocated once (setup_daqp on the first instance): per call
// daqp_update_ldp(M | v | d | sense | unconstrained) (re-forms M, d, normalisation, resets the
// working set = cold start) + daqp_solve(). H = I never changes, so its factor is not redone.
// kTight: primal_tol 1e-9 instead of the default 1e-6 (see README.md: with 1e-6 DAQP stops early on
// a few instances with x off by up to 5e-4).
template <bool kTight>
struct DaqpWorkspace : DaqpBase {
  DAQPWorkspace work;
  static const char* name() { return kTight ? "daqp_ws_ptol1e-9" : "daqp_ws"; }
  void init(const std::vector<Converted>* c, int n) {
    initProblem(c, n);
    std::memset(&work, 0, sizeof work);
    work.settings = nullptr;  // setup_daqp allocates default settings
    if (setup_daqp(&qp, &work, nullptr) < 0) throw std::runtime_error("setup_daqp failed");
    if (kTight) work.settings->primal_tol = 1e-9;
  }
  int solve(int idx) {
    setInstance(idx);
    const int flag = daqp_update_ldp(DAQP_UPDATE_M | DAQP_UPDATE_v | DAQP_UPDATE_d |
                                         DAQP_UPDATE_sense | DAQP_UPDATE_unconstrained,
                                     &work, &qp);
    if (flag < 0) return flag;
    daqp_solve(&res, &work);
    return res.exitflag;
  }
};

// qpmad, fixed sizes: SolverTemplate<double, 3, 0 (no simple bounds), N general rows>.
// H = I passed as its (inverted) Cholesky factor, which a user with a constant Hessian precomputes.
template <int N, qpmad::SolverParameters::HessianType kType>
struct Qpmad {
  using Solver = qpmad::SolverTemplate<double, 3, 0, N>;
  // For N = 1 a fixed 1x3 matrix is a row vector, which qpmad's argument dispatch cannot tell
  // from a bound vector (ambiguous overload), so A is then a dynamic-row matrix with fixed
  // capacity 1x3 (no heap).
  using AType =
      typename std::conditional<N == 1,
                                Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor, 1, 3>,
                                Eigen::Matrix<double, N, 3>>::type;
  struct Data {
    AType A;
    Eigen::Matrix<double, N, 1> Aub;
    Eigen::Matrix<double, 3, 1> h;
  };
  std::vector<Data, Eigen::aligned_allocator<Data>> data;
  Eigen::Matrix<double, N, 1> Alb;
  Eigen::Matrix3d H;
  Eigen::Matrix<double, 3, 1> xs;
  qpmad::SolverParameters param;
  std::unique_ptr<Solver> solver;
  static const char* name() {
    return kType == qpmad::SolverParameters::HESSIAN_INVERTED_CHOLESKY_FACTOR ? "qpmad_invchol"
                                                                              : "qpmad_chol";
  }
  void init(const std::vector<Converted>* c, int) {
    data.resize(c->size());
    for (std::size_t k = 0; k < c->size(); ++k) {
      const Converted& cv = (*c)[k];
      data[k].A.resize(N, 3);
      for (int i = 0; i < N; ++i) {
        for (int j = 0; j < 3; ++j) data[k].A(i, j) = cv.A_rm[3 * i + j];
        data[k].Aub[i] = cv.b[i];
      }
      for (int j = 0; j < 3; ++j) data[k].h[j] = cv.f[j];
    }
    Alb.setConstant(-kInf);
    H.setIdentity();
    param.hessian_type_ = kType;
    solver.reset(new Solver());
  }
  int solve(int idx) {
    const Data& d = data[idx];
    try {
      return static_cast<int>(solver->solve(xs, H, d.h, d.A, Alb, d.Aub, param));
    } catch (const std::exception&) {
      return -2;
    }
  }
  Eigen::Vector3d x() const { return xs; }
  static std::string statusName(int s) {
    return s == 0    ? "OK"
           : s == 4  ? "MAX_ITER"
           : s == -2 ? "exception"
                     : "status_" + std::to_string(s);
  }
};

// eiquadprog RtEiquadprog<3, 0, N>. kInverse = true uses is_inverse_provided_ with m_J = I
// (skips the 3x3 Cholesky); used only in the correctness check (see README.md).
template <int N, bool kInverse>
struct Eiquad {
  using Solver = eiquadprog::solvers::RtEiquadprog<3, 0, N>;
  struct Data {
    Eigen::Matrix<double, N, 3> CI;
    Eigen::Matrix<double, N, 1> ci0;
    Eigen::Matrix<double, 3, 1> g0;
  };
  std::vector<Data, Eigen::aligned_allocator<Data>> data;
  Eigen::Matrix3d H;
  Eigen::Matrix<double, 0, 3> CE;
  Eigen::Matrix<double, 0, 1> ce0;
  Eigen::Matrix<double, 3, 1> xs;
  std::unique_ptr<Solver> solver;
  static const char* name() { return kInverse ? "eiquadprog_rt_invJ" : "eiquadprog_rt"; }
  void init(const std::vector<Converted>* c, int) {
    data.resize(c->size());
    for (std::size_t k = 0; k < c->size(); ++k) {
      const Converted& cv = (*c)[k];
      for (int i = 0; i < N; ++i) {
        for (int j = 0; j < 3; ++j) data[k].CI(i, j) = cv.negA_rm[3 * i + j];
        data[k].ci0[i] = cv.b[i];
      }
      for (int j = 0; j < 3; ++j) data[k].g0[j] = cv.f[j];
    }
    H.setIdentity();
    solver.reset(new Solver());
    if (kInverse) {
      solver->m_J.setIdentity();
      solver->is_inverse_provided_ = true;
    }
  }
  int solve(int idx) {
    const Data& d = data[idx];
    return static_cast<int>(solver->solve_quadprog(H, d.g0, CE, ce0, d.CI, d.ci0, xs));
  }
  Eigen::Vector3d x() const { return xs; }
  static std::string statusName(int s) {
    switch (s) {
      case 0:
        return "OPTIMAL";
      case 1:
        return "INFEASIBLE";
      case 2:
        return "UNBOUNDED";
      case 3:
        return "MAX_ITER_REACHED";
      case 4:
        return "REDUNDANT_EQUALITIES";
      default:
        return "status_" + std::to_string(s);
    }
  }
};

// qpOASES QProblem(3, N), object constructed once per n; every call QProblem::init() (which resets
// the object: cold start from the unconstrained point, no hotstart) + getPrimalSolution().
enum class OasesOpts { kDefault, kMpc, kReliable };
template <OasesOpts kOpts>
struct Oases {
  const std::vector<Converted>* conv;
  std::vector<double> lbA;
  std::unique_ptr<qpOASES::QProblem> qp;
  double xbuf[3];
  int nWSR_max;
  static const char* name() {
    return kOpts == OasesOpts::kDefault ? "qpoases_default"
           : kOpts == OasesOpts::kMpc   ? "qpoases_mpc"
                                        : "qpoases_reliable";
  }
  void init(const std::vector<Converted>* c, int n) {
    conv = c;
    lbA.assign(n, -qpOASES::INFTY);
    qp.reset(new qpOASES::QProblem(3, n));
    qpOASES::Options o;
    if (kOpts == OasesOpts::kMpc) o.setToMPC();
    if (kOpts == OasesOpts::kReliable) o.setToReliable();
    o.printLevel = qpOASES::PL_NONE;
    qp->setOptions(o);
    qp->setPrintLevel(qpOASES::PL_NONE);
    nWSR_max = 10 * (3 + n);
  }
  int solve(int idx) {
    const Converted& c = (*conv)[idx];
    qpOASES::int_t nWSR = nWSR_max;
    const qpOASES::returnValue r =
        qp->init(kIdentity3, c.f, c.A_rm, nullptr, nullptr, lbA.data(), c.b, nWSR);
    qp->getPrimalSolution(xbuf);
    return static_cast<int>(r);
  }
  Eigen::Vector3d x() const { return Eigen::Vector3d(xbuf[0], xbuf[1], xbuf[2]); }
  static std::string statusName(int s) {
    if (s == qpOASES::SUCCESSFUL_RETURN) return "SUCCESSFUL_RETURN";
    if (s == qpOASES::RET_MAX_NWSR_REACHED) return "MAX_NWSR_REACHED";
    if (s == qpOASES::RET_INIT_FAILED_INFEASIBILITY) return "INIT_FAILED_INFEASIBILITY";
    if (s == qpOASES::RET_INIT_FAILED) return "INIT_FAILED";
    return "returnValue_" + std::to_string(s);
  }
};

// OSQP settings: default (timing) or tight (eps_abs = eps_rel = 1e-9, correctness check).
void osqpSettings(OSQPSettings* s, bool tight) {
  osqp_set_default_settings(s);
  s->verbose = 0;
  if (tight) {
    s->eps_abs = 1e-9;
    s->eps_rel = 1e-9;
    s->max_iter = 1000000;
  }
}

std::string osqpStatus(int s) {
  if (s >= 1 && s <= 11) {
    std::string m = OSQP_STATUS_MESSAGE[s];
    std::replace(m.begin(), m.end(), ' ', '_');
    return m;
  }
  if (s < 0) return "setup_error_" + std::to_string(-s);
  return "status_" + std::to_string(s);
}

// Data common to both OSQP variants: P = I and the dense n x 3 CSC pattern of A, l = -OSQP_INFTY.
struct OsqpBase {
  const std::vector<Converted>* conv;
  std::vector<OSQPInt> Pp{0, 1, 2, 3}, Pi{0, 1, 2}, Ap, Ai;
  std::vector<OSQPFloat> Px{1, 1, 1};
  std::vector<OSQPFloat> l;
  OSQPSettings settings;
  OSQPCscMatrix P, A;
  double xbuf[3];
  int n;
  void initProblem(const std::vector<Converted>* c, int n_, bool tight) {
    conv = c;
    n = n_;
    Ap = {0, n, 2 * n, 3 * n};
    Ai.clear();
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < n; ++i) Ai.push_back(i);
    l.assign(n, -OSQP_INFTY);
    osqpSettings(&settings, tight);
    OSQPCscMatrix_set_data(&P, 3, 3, 3, Px.data(), Pi.data(), Pp.data());
  }
  // A <- the CSC matrix of instance idx; returns the instance.
  const Converted& setA(int idx) {
    const Converted& c = (*conv)[idx];
    OSQPCscMatrix_set_data(&A, n, 3, 3 * n, const_cast<double*>(c.A_csc), Ai.data(), Ap.data());
    return c;
  }
  Eigen::Vector3d x() const { return Eigen::Vector3d(xbuf[0], xbuf[1], xbuf[2]); }
  static std::string statusName(int s) { return osqpStatus(s); }
};

// OSQP one-shot: osqp_setup (scaling, KKT assembly + QDLDL factorisation, allocations) +
// osqp_solve + osqp_cleanup, every call.
template <bool kTight>
struct OsqpFull : OsqpBase {
  static const char* name() { return kTight ? "osqp_full_eps1e-9" : "osqp_full"; }
  void init(const std::vector<Converted>* c, int n_) { initProblem(c, n_, kTight); }
  int solve(int idx) {
    const Converted& c = setA(idx);
    OSQPSolver* solver = nullptr;
    const OSQPInt e = osqp_setup(&solver, &P, c.f, &A, l.data(), c.b, n, 3, &settings);
    if (e != 0) {
      if (solver) osqp_cleanup(solver);
      return -static_cast<int>(e);
    }
    osqp_solve(solver);
    const int st = static_cast<int>(solver->info->status_val);
    for (int j = 0; j < 3; ++j) xbuf[j] = solver->solution->x[j];
    osqp_cleanup(solver);
    return st;
  }
};

// OSQP with a solver set up once per n (same sparsity pattern): per call osqp_update_rho(default)
// if rho was adapted by the previous solve, osqp_update_data_mat(A values) (re-scaling +
// refactorisation), osqp_update_data_vec(q, -, u), osqp_solve with warm_starting = 0 (cold start
// from zero iterates).
template <bool kTight>
struct OsqpUpdate : OsqpBase {
  OSQPSolver* solver = nullptr;
  double rho0;
  static const char* name() { return kTight ? "osqp_update_eps1e-9" : "osqp_update"; }
  void init(const std::vector<Converted>* c, int n_) {
    initProblem(c, n_, kTight);
    settings.warm_starting = 0;
    rho0 = settings.rho;
    const Converted& c0 = setA(0);
    if (osqp_setup(&solver, &P, c0.f, &A, l.data(), c0.b, n, 3, &settings) != 0)
      throw std::runtime_error("osqp_setup failed");
  }
  ~OsqpUpdate() {
    if (solver) osqp_cleanup(solver);
  }
  int solve(int idx) {
    const Converted& c = (*conv)[idx];
    if (solver->settings->rho != rho0) osqp_update_rho(solver, rho0);
    OSQPInt e = osqp_update_data_mat(solver, nullptr, nullptr, 0, c.A_csc, nullptr, 3 * n);
    if (e != 0) return -static_cast<int>(100 + e);
    e = osqp_update_data_vec(solver, c.f, nullptr, c.b);
    if (e != 0) return -static_cast<int>(200 + e);
    osqp_solve(solver);
    for (int j = 0; j < 3; ++j) xbuf[j] = solver->solution->x[j];
    return static_cast<int>(solver->info->status_val);
  }
};

// ----- driver ----------------------------------------------------------------------------------

struct Options {
  int calls = 200000;
  bool check_only = false;
  std::vector<std::string> solvers;  // empty = all
  bool wanted(const std::string& s) const {
    return solvers.empty() || std::find(solvers.begin(), solvers.end(), s) != solvers.end();
  }
};

struct Context {
  const std::vector<QpInstance>* pool;
  std::vector<Converted> conv;
  std::vector<Eigen::Vector3d> ours_x;  // our solutions (reference for the cross-check)
  TimerCalibration timer;
  int n;
};

template <class S>
void check(S& s, Context& ctx, bool is_ours) {
  std::map<std::string, int> statuses;
  int dis_ours = 0, dis_true = 0;
  double max_ours = 0, max_true = 0;
  int worst_idx = -1;
  for (int k = 0; k < kPoolSize; ++k) {
    const int st = s.solve(k);
    statuses[S::statusName(st)]++;
    const Eigen::Vector3d x = s.x();
    if (is_ours) ctx.ours_x[k] = x;
    const double d_ours = (x - ctx.ours_x[k]).cwiseAbs().maxCoeff();
    const double d_true = (x - (*ctx.pool)[k].solution).cwiseAbs().maxCoeff();
    if (!(d_ours <= 1e-6)) ++dis_ours;
    if (!(d_true <= 1e-6)) ++dis_true;
    if (!(d_ours <= max_ours)) {
      max_ours = d_ours;
      worst_idx = k;
    }
    max_true = std::max(max_true, d_true);
  }
  std::string st;
  for (const auto& kv : statuses) st += kv.first + ":" + std::to_string(kv.second) + " ";
  std::printf(
      "CHECK n=%d solver=%s dis_vs_ours=%d max_vs_ours=%.3g worst_idx=%d dis_vs_xstar=%d "
      "max_vs_xstar=%.3g statuses=%s\n",
      ctx.n, S::name(), dis_ours, max_ours, worst_idx, dis_true, max_true, st.c_str());
  std::fflush(stdout);
}

template <class S>
void timeIt(S& s, Context& ctx, const Options& opt) {
  const Latency all =
      measureLatency(opt.calls, ctx.timer, [&](int k) { return s.solve(k & (kPoolSize - 1)); });
  const double mean = meanNs(opt.calls, [&](int k) { return s.solve(k & (kPoolSize - 1)); });
  std::printf("TIME n=%d solver=%s p50=%.1f p90=%.1f p99=%.1f max=%.1f mean=%.1f\n", ctx.n,
              S::name(), all.p50, all.p90, all.p99, all.max, mean);
  std::fflush(stdout);
  for (int m = 0; m <= std::min(3, ctx.n); ++m) {
    const Latency l = measureLatency(opt.calls / 4, ctx.timer,
                                     [&](int k) { return s.solve((4 * k + m) & (kPoolSize - 1)); });
    std::printf("TIMEM n=%d solver=%s m=%d p50=%.1f p90=%.1f p99=%.1f max=%.1f\n", ctx.n, S::name(),
                m, l.p50, l.p90, l.p99, l.max);
  }
  std::fflush(stdout);
}

template <class S>
void run(Context& ctx, const Options& opt, bool timed = true) {
  if (!opt.wanted(S::name())) return;
  std::unique_ptr<S> s(new S());
  s->init(&ctx.conv, ctx.n);
  check(*s, ctx, false);
  if (timed && !opt.check_only) timeIt(*s, ctx, opt);
}

template <int N>
void runN(const Options& opt, const TimerCalibration& timer) {
  static const std::vector<QpInstance> pool =
      cbf_teleop::bench::makeQpInstances(N, kPoolSize, kPoolSeed + N);
  Context ctx;
  ctx.pool = &pool;
  ctx.n = N;
  ctx.timer = timer;
  for (const QpInstance& inst : pool) ctx.conv.push_back(convert(inst.problem));
  ctx.ours_x.assign(kPoolSize, Eigen::Vector3d::Zero());
  {
    Ours o;
    o.pool = &pool;
    check(o, ctx, true);
    if (!opt.check_only && opt.wanted("ours")) timeIt(o, ctx, opt);
  }
  run<DaqpQuadprog>(ctx, opt);
  run<DaqpWorkspace<false>>(ctx, opt);
  run<DaqpWorkspace<true>>(ctx, opt);
  run<Qpmad<N, qpmad::SolverParameters::HESSIAN_CHOLESKY_FACTOR>>(ctx, opt);
  run<Qpmad<N, qpmad::SolverParameters::HESSIAN_INVERTED_CHOLESKY_FACTOR>>(ctx, opt);
  run<Eiquad<N, false>>(ctx, opt);
  run<Eiquad<N, true>>(ctx, opt, /*timed=*/false);
  run<Oases<OasesOpts::kDefault>>(ctx, opt);
  run<Oases<OasesOpts::kMpc>>(ctx, opt);
  run<Oases<OasesOpts::kReliable>>(ctx, opt);
  run<OsqpFull<false>>(ctx, opt);
  run<OsqpFull<true>>(ctx, opt, /*timed=*/false);
  run<OsqpUpdate<false>>(ctx, opt);
  run<OsqpUpdate<true>>(ctx, opt, /*timed=*/false);
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--calls") == 0 && i + 1 < argc) {
      opt.calls = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--check_only") == 0) {
      opt.check_only = true;
    } else if (std::strcmp(argv[i], "--solvers") == 0 && i + 1 < argc) {
      std::string s = argv[++i];
      std::size_t pos;
      while ((pos = s.find(',')) != std::string::npos) {
        opt.solvers.push_back(s.substr(0, pos));
        s.erase(0, pos + 1);
      }
      if (!s.empty()) opt.solvers.push_back(s);
    } else {
      std::fprintf(stderr, "usage: %s [--calls N] [--check_only] [--solvers a,b]\n", argv[0]);
      return 1;
    }
  }
  const TimerCalibration timer = cbf_teleop::bench::calibrateTimer();
  std::printf(
      "INFO calls=%d ns_per_tick=%.5f timer_overhead_ns=%.1f timer_resolution_ns=%.1f "
      "osqp=%s\n",
      opt.calls, timer.ns_per_tick, timer.overheadNs(), timer.resolutionNs(), osqp_version());
  runN<1>(opt, timer);
  runN<6>(opt, timer);
  runN<12>(opt, timer);
  runN<20>(opt, timer);
  runN<32>(opt, timer);
  return 0;
}
