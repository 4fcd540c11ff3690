// GLPK path for the exact L1 reference (recon/exact_lp.hpp).
//
// GLPK reports internal errors by printing a message and calling abort(). We validate the input
// first, and as a safety net install glp_error_hook, which longjmps back to run_glpk; there the
// thread's GLPK environment (unusable after an error) is freed with glp_free_env. The longjmp
// skips only GLPK's C frames and build_and_solve, which hold no objects with destructors.
// Terminal output is swallowed by a hook, which also keeps an error's message for the status.
#include "recon/exact_lp.hpp"

#include <glpk.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <csetjmp>
#include <cstring>
#include <mutex>

#include <tbb/parallel_for.h>

#include "core/errors.hpp"

namespace hcsl::recon {
namespace {

// The LP in GLPK's 1-based triplet form (index 0 unused), built before any glp_* call.
struct LpData {
  int m = 0, n = 0, nnz = 0;
  std::vector<int> ia, ja;
  std::vector<double> ar;
  const double* y = nullptr;
  const double* w = nullptr;
  double epsilon = 0.0;
};

// Plain data only: it is what the hooks see.
struct GlpkGuard {
  std::jmp_buf jump;
  char message[256];
};

struct Outcome {
  int ret = 0;             // non-zero return code of glp_simplex / glp_exact
  int status = GLP_UNDEF;  // glp_get_status
};

extern "C" {
static int swallow_output(void* info, const char* s) {
  char* msg = static_cast<GlpkGuard*>(info)->message;
  const std::size_t used = std::strlen(msg);
  if (used + 1 < sizeof(GlpkGuard::message))
    std::strncat(msg, s, sizeof(GlpkGuard::message) - used - 1);
  return 1;  // non-zero: GLPK prints nothing
}
static void on_glpk_error(void* info) {
  std::longjmp(static_cast<GlpkGuard*>(info)->jump, 1);
}
}

// Builds the LP, solves it and copies x into `x` (n entries). Only trivially destructible locals.
void build_and_solve(const LpData& lp, bool exact, double* x, Outcome* out) {
  glp_prob* prob = glp_create_prob();
  glp_set_obj_dir(prob, GLP_MIN);
  if (lp.m > 0) glp_add_rows(prob, lp.m);
  glp_add_cols(prob, lp.n);
  for (int i = 0; i < lp.m; ++i) {
    const double lo = lp.y[i] - lp.epsilon, hi = lp.y[i] + lp.epsilon;
    glp_set_row_bnds(prob, i + 1, lo < hi ? GLP_DB : GLP_FX, lo < hi ? lo : lp.y[i], hi);
  }
  for (int j = 0; j < lp.n; ++j) {
    glp_set_col_bnds(prob, j + 1, GLP_LO, 0.0, 0.0);
    glp_set_obj_coef(prob, j + 1, lp.w[j]);
  }
  glp_load_matrix(prob, lp.nnz, lp.ia.data(), lp.ja.data(), lp.ar.data());
  glp_scale_prob(prob, GLP_SF_AUTO);

  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_ON;
  out->ret = glp_simplex(prob, &parm);
  if (out->ret == GLP_ENOPFS || out->ret == GLP_ENODFS) {
    // The presolver proved there is no optimum but not which case: the plain simplex tells.
    parm.presolve = GLP_OFF;
    out->ret = glp_simplex(prob, &parm);
  }
  out->status = out->ret == 0 ? glp_get_status(prob) : GLP_UNDEF;
  if (exact && out->status == GLP_OPT) {
    out->ret = glp_exact(prob, &parm);  // rational simplex from the current (optimal) basis
    out->status = out->ret == 0 ? glp_get_status(prob) : GLP_UNDEF;
  }
  for (int j = 0; j < lp.n; ++j)
    x[j] = out->status == GLP_OPT ? std::max(0.0, glp_get_col_prim(prob, j + 1)) : 0.0;
  glp_delete_prob(prob);
}

// False after a GLPK error (the message is in guard->message).
bool run_glpk(const LpData& lp, bool exact, double* x, Outcome* out, GlpkGuard* guard) {
  guard->message[0] = '\0';
  if (setjmp(guard->jump) != 0) {
    glp_free_env();  // the environment is unusable after an error; the next call makes a new one
    return false;
  }
  glp_term_hook(swallow_output, guard);
  glp_error_hook(on_glpk_error, guard);
  glp_term_out(GLP_OFF);
  build_and_solve(lp, exact, x, out);
  glp_error_hook(nullptr, nullptr);  // leave no pointer to this stack frame behind
  glp_term_hook(nullptr, nullptr);
  return true;
}

// Debian's GLPK 5.0 keeps its environment in thread-local storage (glp_config("TLS") is
// "_Thread_local"), so calls on per-call problem objects may run concurrently. A build without
// TLS shares one global environment: then every call is serialised by this mutex.
std::unique_lock<std::mutex> lock_glpk_if_shared() {
  static const bool tls = glp_config("TLS") != nullptr;
  static std::mutex mutex;
  return tls ? std::unique_lock<std::mutex>() : std::unique_lock<std::mutex>(mutex);
}

std::string validate(const Matrix& phi, const Vector& y, const Vector& w, double epsilon) {
  if (phi.cols() == 0) return "Phi has no columns";
  if (phi.rows() >= INT_MAX || phi.cols() >= INT_MAX) return "Phi is too large for GLPK";
  if (y.size() != phi.rows())
    return "y has " + std::to_string(y.size()) + " entries, Phi has " + std::to_string(phi.rows()) +
           " rows";
  if (w.size() != 0 && w.size() != phi.cols())
    return "weights have " + std::to_string(w.size()) + " entries, Phi has " +
           std::to_string(phi.cols()) + " columns";
  if (!phi.allFinite()) return "Phi has a non-finite entry";
  if (!y.allFinite()) return "y has a non-finite entry";
  if (!w.allFinite()) return "weights have a non-finite entry";
  if (!std::isfinite(epsilon) || epsilon < 0.0) return "epsilon_inf must be finite and >= 0";
  if ((phi.array() != 0.0).count() >= INT_MAX) return "Phi has too many non-zeros for GLPK";
  return {};
}

}  // namespace

ExactLpResult solve_l1_lp_exact(const Matrix& phi, const Vector& y, const Vector& weights,
                                double epsilon_inf, bool exact_arithmetic) {
  const auto start = std::chrono::steady_clock::now();
  ExactLpResult result;
  result.x = Vector::Zero(phi.cols());
  auto finish = [&](LpStatus status, std::string error = {}) {
    result.status = status;
    result.error = std::move(error);
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  };
  if (std::string bad = validate(phi, y, weights, epsilon_inf); !bad.empty())
    return finish(LpStatus::kError, bad);

  const Vector w = weights.size() == 0 ? Vector::Ones(phi.cols()) : weights;
  LpData lp;
  lp.m = static_cast<int>(phi.rows());
  lp.n = static_cast<int>(phi.cols());
  lp.y = y.data();
  lp.w = w.data();
  lp.epsilon = epsilon_inf;
  lp.ia = {0};  // 1-based: entry 0 unused
  lp.ja = {0};
  lp.ar = {0.0};
  for (int j = 0; j < lp.n; ++j)  // sparse: zeros are skipped
    for (int i = 0; i < lp.m; ++i)
      if (const double v = phi(i, j); v != 0.0) {
        lp.ia.push_back(i + 1);
        lp.ja.push_back(j + 1);
        lp.ar.push_back(v);
      }
  lp.nnz = static_cast<int>(lp.ar.size()) - 1;

  Outcome out;
  GlpkGuard guard;
  bool ran = false;
  {
    const std::unique_lock<std::mutex> lock = lock_glpk_if_shared();
    ran = run_glpk(lp, exact_arithmetic, result.x.data(), &out, &guard);
  }
  if (!ran) {
    result.x.setZero();
    std::string msg = guard.message;
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    return finish(LpStatus::kError, "GLPK: " + msg);
  }
  if (out.ret != 0)
    return finish(LpStatus::kError, "GLPK solver returned code " + std::to_string(out.ret));
  switch (out.status) {
    case GLP_OPT:
      result.objective = w.dot(result.x);
      return finish(LpStatus::kOptimal);
    case GLP_NOFEAS:
      return finish(LpStatus::kInfeasible);
    case GLP_UNBND:
      return finish(LpStatus::kUnbounded);
    default:
      return finish(LpStatus::kError, "GLPK status " + std::to_string(out.status));
  }
}

std::string_view to_string(LpStatus status) {
  switch (status) {
    case LpStatus::kOptimal:
      return "optimal";
    case LpStatus::kInfeasible:
      return "infeasible";
    case LpStatus::kUnbounded:
      return "unbounded";
    case LpStatus::kError:
      return "error";
  }
  return "error";
}

LpStatus lp_status_from_string(std::string_view text) {
  for (LpStatus s :
       {LpStatus::kOptimal, LpStatus::kInfeasible, LpStatus::kUnbounded, LpStatus::kError})
    if (to_string(s) == text) return s;
  throw ValueError("unknown LP status '" + std::string(text) +
                   "' (expected optimal, infeasible, unbounded or error)");
}

std::vector<ExactLpResult> solve_l1_lp_exact_rows(const Matrix& phi, const Matrix& y,
                                                  const std::vector<int>& columns,
                                                  double epsilon_inf) {
  std::vector<ExactLpResult> results(columns.size());
  // No lock here: GLPK's environment is thread-local in Debian's build (see lock_glpk_if_shared).
  tbb::parallel_for(std::size_t{0}, columns.size(), [&](std::size_t k) {
    const int c = columns[k];
    if (c >= 0 && c < y.cols()) {
      results[k] = solve_l1_lp_exact(phi, y.col(c), {}, epsilon_inf);
      return;
    }
    results[k].x = Vector::Zero(phi.cols());
    results[k].status = LpStatus::kError;
    results[k].error = "column " + std::to_string(c) + " out of range (Y has " +
                       std::to_string(y.cols()) + " columns)";
  });
  return results;
}

}  // namespace hcsl::recon
