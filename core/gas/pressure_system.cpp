// The pressure-correction system with Eigen (core/gas/pressure_system.hpp).
#include "core/gas/pressure_system.hpp"

// GCC 12 reports false "may be used uninitialized" warnings inside its own
// AVX-512 intrinsics when Eigen is instantiated with -march=native.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include <sstream>
#include <type_traits>

#include "core/common/errors.hpp"
#include "core/common/format.hpp"
#include "core/gas/gas_solver.hpp"
#include "core/output/state_file.hpp"

namespace dpm {

using SpRow = ::Eigen::SparseMatrix<double, ::Eigen::RowMajor, int>;
using SpCol = ::Eigen::SparseMatrix<double, ::Eigen::ColMajor, int>;
using Vector = ::Eigen::VectorXd;

struct PressureSystem::Eigen {
  SpRow A;
  SpCol A_col;  // the direct solvers' copy
  Vector rhs, dp;
  std::unique_ptr<
      ::Eigen::ConjugateGradient<SpRow, ::Eigen::Lower | ::Eigen::Upper,
                                 ::Eigen::IncompleteCholesky<double, ::Eigen::Lower, ::Eigen::AMDOrdering<int>>>>
      cg;
  std::unique_ptr<::Eigen::BiCGSTAB<SpRow, ::Eigen::IncompleteLUT<double>>> bicg;
  std::unique_ptr<::Eigen::SimplicialLDLT<SpCol>> ldlt;
  std::unique_ptr<::Eigen::SparseLU<SpCol>> lu;
};

namespace {

[[noreturn]] void fail_linear(const char* name, double error, long its, double time, double tolerance,
                              int max_iterations) {
  std::ostringstream o;
  o << "gas: the linear solver (" << name << ") did not converge in the step from t = " << time << " s: relative "
    << "residual " << error << " after " << its << " iterations (gas.linear_tolerance = " << tolerance
    << ", gas.linear_max_iterations = " << max_iterations
    << "); raise gas.linear_max_iterations, or set gas.linear_solver = \"direct\"";
  throw NumericalError(o.str());
}

}  // namespace

PressureSystem::PressureSystem(const GasSpec& spec, int nx, int ny, const std::vector<int>& unknown, bool symmetric)
    : m_(std::make_unique<Eigen>()), solver_(spec.linear_solver), tolerance_(spec.linear_tolerance),
      max_iterations_(spec.linear_max_iterations) {
  const int n = nx * ny;
  auto C = [&](int i, int j) { return j * (nx + 2) + i; };
  std::vector<::Eigen::Triplet<double, int>> t;
  t.reserve(5 * n);
  for (int j = 1; j <= ny; ++j)
    for (int i = 1; i <= nx; ++i) {
      const int r = unknown[C(i, j)];
      t.emplace_back(r, r, 1.0);
      for (int c : {C(i - 1, j), C(i + 1, j), C(i, j - 1), C(i, j + 1)})
        if (unknown[c] >= 0) t.emplace_back(r, unknown[c], 0.0);
    }
  SpRow& A = m_->A;
  A.resize(n, n);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  rows_.assign(n, Row{});
  for (int j = 1; j <= ny; ++j)
    for (int i = 1; i <= nx; ++i) {
      const int r = unknown[C(i, j)];
      Row& q = rows_[r];
      for (int k = A.outerIndexPtr()[r]; k < A.outerIndexPtr()[r + 1]; ++k) {
        const int col = A.innerIndexPtr()[k];
        if (col == r) q.d = k;
        else if (col == unknown[C(i - 1, j)]) q.w = k;
        else if (col == unknown[C(i + 1, j)]) q.e = k;
        else if (col == unknown[C(i, j - 1)]) q.s = k;
        else if (col == unknown[C(i, j + 1)]) q.n = k;
      }
    }
  m_->rhs.setZero(n);
  m_->dp.setZero(n);
  if (solver_ == GasLinearSolver::Iterative) {
    if (symmetric) {
      m_->cg = std::make_unique<std::remove_reference_t<decltype(*m_->cg)>>();
      m_->cg->setTolerance(tolerance_);
      m_->cg->setMaxIterations(max_iterations_);
      m_->cg->analyzePattern(A);
    } else {
      m_->bicg = std::make_unique<std::remove_reference_t<decltype(*m_->bicg)>>();
      m_->bicg->setTolerance(tolerance_);
      m_->bicg->setMaxIterations(max_iterations_);
      m_->bicg->analyzePattern(A);
    }
  } else {
    m_->A_col = A;
    if (symmetric) {
      m_->ldlt = std::make_unique<::Eigen::SimplicialLDLT<SpCol>>();
      m_->ldlt->analyzePattern(m_->A_col);
    } else {
      m_->lu = std::make_unique<::Eigen::SparseLU<SpCol>>();
      m_->lu->analyzePattern(m_->A_col);
    }
  }
}

PressureSystem::~PressureSystem() = default;

int PressureSystem::rows() const { return static_cast<int>(rows_.size()); }
const PressureSystem::Row& PressureSystem::row(int r) const { return rows_[r]; }
double* PressureSystem::values() { return m_->A.valuePtr(); }
double* PressureSystem::rhs() { return m_->rhs.data(); }
const double* PressureSystem::correction() const { return m_->dp.data(); }
bool PressureSystem::needs_matrix() const { return need_factor_ || solver_ == GasLinearSolver::Iterative; }

long PressureSystem::solve(double time, bool& fresh, GasTotals& totals) {
  Eigen& m = *m_;
  long its = 0;
  const bool first = need_factor_;
  fresh = first;
  if (first) ++totals.factorizations;
  need_factor_ = false;
  if (m.cg) {
    if (first) m.cg->factorize(m.A);
    m.dp = m.cg->solve(m.rhs);
    its = m.cg->iterations();
    if (m.cg->info() != ::Eigen::Success || !m.dp.allFinite())
      fail_linear("conjugate gradient", m.cg->error(), its, time, tolerance_, max_iterations_);
  } else if (m.bicg) {
    if (first) m.bicg->factorize(m.A);
    m.dp = m.bicg->solve(m.rhs);
    its = m.bicg->iterations();
    if (m.bicg->info() != ::Eigen::Success || !m.dp.allFinite())
      fail_linear("BiCGSTAB", m.bicg->error(), its, time, tolerance_, max_iterations_);
  } else {
    if (first) {
      m.A_col = m.A;
      if (m.ldlt) m.ldlt->factorize(m.A_col);
      else m.lu->factorize(m.A_col);
    }
    const bool ok = m.ldlt ? m.ldlt->info() == ::Eigen::Success : m.lu->info() == ::Eigen::Success;
    if (!ok) throw NumericalError("gas: the sparse direct factorisation failed at t = " + fmt(time) + " s");
    m.dp = m.ldlt ? Vector(m.ldlt->solve(m.rhs)) : Vector(m.lu->solve(m.rhs));
    if (!m.dp.allFinite())
      throw NumericalError("gas: the sparse direct solve gave non-finite values at t = " + fmt(time) + " s");
  }
  if (first && (m.cg || m.bicg)) factored_.assign(m.A.valuePtr(), m.A.valuePtr() + m.A.nonZeros());
  if (first) iterations_after_refresh_ = its;
  else if (its > 2 * iterations_after_refresh_ + 2) need_factor_ = true;
  return its;
}

std::size_t PressureSystem::bytes() const {
  const Eigen& m = *m_;
  // matrix (value + index), its column-major copy, and the factor or preconditioner
  const std::size_t entry = sizeof(double) + sizeof(int);
  std::size_t b = static_cast<std::size_t>(m.A.nonZeros() + m.A_col.nonZeros()) * entry;
  if (m.ldlt) b += static_cast<std::size_t>(m.ldlt->matrixL().nestedExpression().nonZeros()) * entry;
  else if (m.lu) b += static_cast<std::size_t>(m.lu->nnzL() + m.lu->nnzU()) * entry;
  else b += 3 * static_cast<std::size_t>(m.A.nonZeros()) * entry;  // incomplete factor with its fill, about
  return b;
}

void PressureSystem::save(StateWriter& w) const {
  const Eigen& m = *m_;
  w.put("gas/system/need_factor", need_factor_);
  w.put("gas/system/iterations_after_refresh", iterations_after_refresh_);
  // the matrix of the factorisation in use: the direct solvers' copy, or
  // the iterative solvers' values at their last refresh
  const bool direct = m.ldlt || m.lu;
  std::vector<double> values;
  if (!need_factor_) {
    if (direct) values.assign(m.A_col.valuePtr(), m.A_col.valuePtr() + m.A_col.nonZeros());
    else values = factored_;
  }
  w.put("gas/system/factored", values);
}

void PressureSystem::restore(const StateReader& r) {
  Eigen& m = *m_;
  r.get("gas/system/need_factor", need_factor_);
  r.get("gas/system/iterations_after_refresh", iterations_after_refresh_);
  const std::vector<double> values = r.vec<double>("gas/system/factored");
  if (need_factor_) return;  // the next solve factorises
  const bool direct = m.ldlt || m.lu;
  const long nnz = direct ? m.A_col.nonZeros() : m.A.nonZeros();
  if (static_cast<long>(values.size()) != nnz)
    throw std::runtime_error("the checkpoint " + r.path() + " holds a pressure matrix of another pattern");
  if (direct) {
    std::copy(values.begin(), values.end(), m.A_col.valuePtr());
    if (m.ldlt) m.ldlt->factorize(m.A_col);
    else m.lu->factorize(m.A_col);
  } else {
    // the preconditioner from the values it was made from; A itself is
    // assembled again before every iterative solve
    std::copy(values.begin(), values.end(), m.A.valuePtr());
    if (m.cg) m.cg->factorize(m.A);
    else m.bicg->factorize(m.A);
    factored_ = values;
  }
}

}  // namespace dpm
