// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
//
// Reproducer for the DAQP/ours disagreements: prints the instance (%.17g) and the solutions of
// ours, DAQP (daqp_quadprog, default settings and tightened primal_tol) and the known minimiser x*.
//
//   daqp_repro <rows n> <instance index>     e.g. daqp_repro 12 3630, daqp_repro 20 3602
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "../qp_instances.h"
#include "cbf_teleop/core/qp.h"
extern "C" {
#include "api.h"
}
int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <rows 1..32> <instance 0..4095>\n", argv[0]);
    return 1;
  }
  const int n = std::atoi(argv[1]), idx = std::atoi(argv[2]);
  const auto pool = cbf_teleop::bench::makeQpInstances(n, 4096, 20260101 + n);
  const auto& inst = pool[idx];
  const auto& p = inst.problem;
  std::printf("n=%d idx=%d active_rows(m)=%d\nu = %.17g %.17g %.17g\nx* = %.17g %.17g %.17g\n", n,
              idx, inst.active_rows, p.target[0], p.target[1], p.target[2], inst.solution[0],
              inst.solution[1], inst.solution[2]);
  for (int i = 0; i < n; ++i)
    std::printf("row %2d: a = % .17g % .17g % .17g  b = % .17g  a.x*-b = % .3g\n", i, p.ax[i],
                p.ay[i], p.az[i], p.b[i],
                p.ax[i] * inst.solution[0] + p.ay[i] * inst.solution[1] +
                    p.az[i] * inst.solution[2] - p.b[i]);
  const auto sol = cbf_teleop::solveQp(p);
  std::printf("ours: %s x = %.17g %.17g %.17g active=", cbf_teleop::toString(sol.status), sol.x[0],
              sol.x[1], sol.x[2]);
  for (int k = 0; k < sol.active.size; ++k)
    std::printf("%d(lam %.3g) ", sol.active.rows[k], sol.active.multipliers[k]);
  std::printf("\n");
  double A[96], f[3] = {-p.target[0], -p.target[1], -p.target[2]}, bu[32], bl[32], lam[32], x[3];
  double H[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int i = 0; i < n; ++i) {
    A[3 * i] = p.ax[i];
    A[3 * i + 1] = p.ay[i];
    A[3 * i + 2] = p.az[i];
    bu[i] = p.b[i];
    bl[i] = -DAQP_INF;
  }
  for (double ptol : {1e-6, 1e-9, 1e-12}) {
    DAQPProblem qp;
    std::memset(&qp, 0, sizeof qp);
    qp.n = 3;
    qp.m = n;
    qp.H = H;
    qp.f = f;
    qp.A = A;
    qp.bupper = bu;
    qp.blower = bl;
    DAQPSettings s;
    daqp_default_settings(&s);
    s.primal_tol = ptol;
    DAQPResult r;
    std::memset(&r, 0, sizeof r);
    r.x = x;
    r.lam = lam;
    daqp_quadprog(&r, &qp, &s);
    double maxviol = -1e300;
    for (int i = 0; i < n; ++i) {
      const double v = A[3 * i] * x[0] + A[3 * i + 1] * x[1] + A[3 * i + 2] * x[2] - bu[i];
      if (v > maxviol) maxviol = v;
    }
    std::printf(
        "daqp primal_tol=%g: exitflag=%d iter=%d x = %.17g %.17g %.17g  |x-x*|inf=%.3g "
        "max(Ax-b)=%.3g active:",
        ptol, r.exitflag, r.iter, x[0], x[1], x[2],
        std::max({std::abs(x[0] - inst.solution[0]), std::abs(x[1] - inst.solution[1]),
                  std::abs(x[2] - inst.solution[2])}),
        maxviol);
    for (int i = 0; i < n; ++i)
      if (lam[i] != 0) std::printf(" %d(lam %.3g)", i, lam[i]);
    std::printf("\n");
  }
}
