// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace cbf_teleop {

/// Maximum number of inequality rows of a QpProblem (input limits plus barrier rows).
constexpr int kQpMaxRows = 32;

/// Outcome of a QP solve.
enum class QpStatus : std::uint8_t {
  kOptimal = 0,         ///< KKT point found; x is the unique minimiser.
  kRelaxed = 1,         ///< Soft rows were infeasible with the hard rows; they were relaxed (see
                        ///< solveQpRelaxed()). x satisfies every hard row.
  kInfeasible = 2,      ///< The rows have no common point (solveQp), or the hard rows alone have
                        ///< none (solveQpRelaxed). x is the last dual-feasible iterate.
  kIterationLimit = 3,  ///< The answer needed more than Settings::max_iterations active-set
                        ///< changes, or (rarely, with ‖u‖ many orders above ‖x‖) an active row
                        ///< is still violated after refinement. x is the last iterate (finite).
  kInvalidInput = 4,  ///< A non-finite number, a non-positive weight or a zero row. x = 0.
                      ///< Precisely: num_rows outside [0, kQpMaxRows]; a NaN or ±∞ in A, b or
                      ///< u, or |b_i| or |u_j| above 1e100; a weight outside [1e-20, 1e20];
                      ///< a row with ‖a_i‖ outside
                      ///< [1e-50, 1e50] (these ranges keep the solver's closed forms free of
                      ///< overflow); a negative or non-finite tolerance in QpSettings.
};

/// Human-readable name of a status ("optimal", "relaxed", ...).
const char* toString(QpStatus status);

/// A strictly convex QP in three variables with a diagonal Hessian:
///
///   minimise   Σ_j w_j (x_j − u_j)²        (eq. (11): û = argmin ‖û − u‖², optionally weighted)
///   subject to a_iᵀ x ≤ b_i,  i = 0 … num_rows−1   (eq. (16): A û ≤ b)
///
/// Rows are stored column-wise (structure of arrays) so one pass over them vectorises. Capacity is
/// fixed; nothing allocates. Rows may be duplicated, parallel or linearly dependent, and more than
/// three may pass through one vertex.
struct QpProblem {
  int num_rows = 0;
  alignas(32) std::array<double, kQpMaxRows> ax{};   ///< First column of A.
  alignas(32) std::array<double, kQpMaxRows> ay{};   ///< Second column of A.
  alignas(32) std::array<double, kQpMaxRows> az{};   ///< Third column of A.
  alignas(32) std::array<double, kQpMaxRows> b{};    ///< Right-hand side.
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< u, the unconstrained minimiser.
  Eigen::Vector3d weight = Eigen::Vector3d::Ones();  ///< w > 0, the Hessian diagonal (×2).

  /// Removes every row; keeps target and weight.
  void clear() { num_rows = 0; }
  /// Appends a_ᵀ x ≤ b_. Returns false (and adds nothing) when the problem is full.
  bool addRow(const Eigen::Vector3d& a, double b_);
};

/// Active set of a solution: up to three linearly independent rows, by index into the problem.
/// Entries past `size` are −1 (rows) and 0 (multipliers). Feed it back as the warm start of the
/// next, slightly different problem (see solveQp()).
struct QpActiveSet {
  int size = 0;
  std::array<std::int8_t, 3> rows{{-1, -1, -1}};
  /// Lagrange multipliers λ ≥ 0 of the rows, in the problem's (unweighted) scaling:
  /// W(x − u) + Σ λ_k a_k = 0 with W = diag(weight).
  std::array<double, 3> multipliers{{0.0, 0.0, 0.0}};
};

struct QpSolution {
  QpStatus status = QpStatus::kInvalidInput;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  ///< Always finite.
  QpActiveSet active;
  int iterations = 0;  ///< Active-set changes (additions plus removals, including rows dropped
                       ///< from a warm start); 0 when u is feasible or the warm start is optimal.
  /// solveQpRelaxed() only: the uniform relaxation s ≥ 0 [units of b per unit-norm row] applied to
  /// every soft row: a_iᵀ x ≤ b_i + s‖a_i‖. 0 when nothing was relaxed.
  double relaxation = 0.0;
};

struct QpSettings {
  /// Largest number of active-set changes before QpStatus::kIterationLimit.
  int max_iterations = 64;
  /// A row counts as violated when a_iᵀx − b_i > (feasibility_tolerance + 64 ε ‖x‖∞) · ‖a_i‖
  /// (units of x; ε = 2.2e-16). The second term is the rounding error of evaluating a row at a
  /// vertex of others and matters only for ‖x‖ ≳ 1e2 · feasibility_tolerance / ε.
  /// Violations below ~1e-150 ‖a_i‖ (a distance below ~1e-150 from the plane) are not detected
  /// even with a tolerance of 0 (their squares underflow in the test).
  double feasibility_tolerance = 1e-12;
  /// solveQpRelaxed(): bisection stops when the bracket on s is below this [units of x].
  double relaxation_tolerance = 1e-9;
};

/// Solves the QP with a dual active-set method (Goldfarb–Idnani, specialised to three variables
/// and a diagonal Hessian). Starts from `warm` when given: its rows are re-used if they are valid
/// for this problem (in range, distinct, linearly independent), the equality-constrained
/// minimiser for them is rebuilt and rows whose multipliers come out negative are dropped;
/// an invalid warm set is ignored (cold start from the unconstrained minimiser u). The answer does
/// not depend on the warm start beyond rounding; an unchanged active set costs no iterations.
/// Degenerate rows (duplicates, parallel or anti-parallel pairs, more than three through one
/// vertex, nearly dependent rows) are handled; memory beyond num_rows is never used.
/// No heap allocation, no exceptions, no I/O; thread-safe (no shared state).
/// Postcondition: status kOptimal ⇒ x satisfies every row within the tolerance and the active
/// multipliers are ≥ 0 (KKT). x is finite for every status; a feasible u is returned unchanged
/// (bit for bit).
QpSolution solveQp(const QpProblem& problem, const QpSettings& settings = QpSettings(),
                   const QpActiveSet* warm = nullptr);

/// Solves the QP whose first `num_hard_rows` rows are hard (input limits) and the rest soft
/// (safety). When all rows are feasible together this is solveQp(). Otherwise the policy is:
/// the hard rows hold, and the soft rows are relaxed by the least uniform violation
///   s* = min { s ≥ 0 : ∃x, hard rows hold, a_iᵀ x ≤ b_i + s‖a_i‖ for every soft row },
/// found by bisection to settings.relaxation_tolerance (rounded up, so the result is feasible);
/// x is then the solveQp() minimiser of the relaxed problem and status is kRelaxed; `active`
/// refers to the rows of that problem and `iterations` to its final solve. The bisection costs
/// about log₂(s*/relaxation_tolerance) solves, so it is meant for the rare infeasible step.
/// If the hard rows alone are infeasible, status is kInfeasible and x is finite.
/// kInvalidInput also for num_hard_rows outside [0, num_rows] or a relaxation_tolerance that is
/// not positive and finite.
QpSolution solveQpRelaxed(const QpProblem& problem, int num_hard_rows,
                          const QpSettings& settings = QpSettings(),
                          const QpActiveSet* warm = nullptr);

}  // namespace cbf_teleop
