#include "calibration/inverse.hpp"
#include "calibration/local_solve.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace calibration {

namespace {

using detail::run_local;

constexpr int kPrimes[32] = {2,  3,  5,  7,  11, 13, 17, 19, 23, 29,  31,  37,  41,  43,  47,  53,
                             59, 61, 67, 71, 73, 79, 83, 89, 97, 101, 103, 107, 109, 113, 127, 131};

double radical_inverse(long long i, int base) {
  double f = 1.0, r = 0.0;
  while (i > 0) {
    f /= base;
    r += f * static_cast<double>(i % base);
    i /= base;
  }
  return r;
}

struct Problem {
  const PolynomialModel* model;
  double target;
  Eigen::VectorXd anchor;
  double mu;
};

Eigen::Map<const Eigen::VectorXd> as_vec(const std::vector<double>& v) {
  return {v.data(), static_cast<Eigen::Index>(v.size())};
}

double penalty_objective(const std::vector<double>& xv, std::vector<double>& grad, void* data) {
  const auto* p = static_cast<const Problem*>(data);
  const Eigen::VectorXd x = as_vec(xv);
  const double r = p->model->predict(x) - p->target;
  if (!grad.empty()) {
    const Eigen::VectorXd g = 2.0 * r * p->model->gradient(x) + 2.0 * p->mu * (x - p->anchor);
    std::copy(g.data(), g.data() + g.size(), grad.begin());
  }
  return r * r + p->mu * (x - p->anchor).squaredNorm();
}

double distance_objective(const std::vector<double>& xv, std::vector<double>& grad, void* data) {
  const auto* p = static_cast<const Problem*>(data);
  const Eigen::VectorXd d = as_vec(xv) - p->anchor;
  if (!grad.empty())
    for (Eigen::Index j = 0; j < d.size(); ++j) grad[static_cast<std::size_t>(j)] = 2.0 * d(j);
  return d.squaredNorm();
}

double level_constraint(const std::vector<double>& xv, std::vector<double>& grad, void* data) {
  const auto* p = static_cast<const Problem*>(data);
  const Eigen::VectorXd x = as_vec(xv);
  if (!grad.empty()) {
    const Eigen::VectorXd g = p->model->gradient(x);
    std::copy(g.data(), g.data() + g.size(), grad.begin());
  }
  return p->model->predict(x) - p->target;
}

// Newton steps along the gradient onto the level set, clipped to the box.
void project(const Problem& p, Eigen::VectorXd& x, const Eigen::VectorXd& lo,
             const Eigen::VectorXd& hi, double tol) {
  for (int it = 0; it < 50; ++it) {
    const double r = p.model->predict(x) - p.target;
    if (std::abs(r) <= tol) return;
    const Eigen::VectorXd g = p.model->gradient(x);
    const double g2 = g.squaredNorm();
    if (!(g2 > 1e-300)) return;
    x = (x - (r / g2) * g).cwiseMax(lo).cwiseMin(hi);
  }
}

}  // namespace

Eigen::MatrixXd halton_points(int n, int dim) {
  if (dim < 1 || dim > 32) throw std::invalid_argument("halton: dim must be in 1..32");
  if (n < 0) throw std::invalid_argument("halton: n < 0");
  Eigen::MatrixXd h(n, dim);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < dim; ++j) h(i, j) = radical_inverse(i + 1, kPrimes[j]);
  return h;
}

Eigen::MatrixXd start_points(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, int n_halton) {
  const int k = static_cast<int>(lo.size());
  Eigen::MatrixXd starts(n_halton + 1, k);
  starts.row(0) = (0.5 * (lo + hi)).transpose();
  if (n_halton > 0) {
    const Eigen::MatrixXd u = halton_points(n_halton, k);
    for (int i = 0; i < n_halton; ++i)
      starts.row(i + 1) = (lo.array() + u.row(i).transpose().array() * (hi - lo).array()).transpose();
  }
  return starts;
}

InverseResult inverse_solve(const PolynomialModel& model, double target,
                            const InverseOptions& o) {
  const int k = model.factors();
  if (k < 1) throw std::invalid_argument("inverse solve: model has no factors");
  if (!std::isfinite(target)) throw std::invalid_argument("inverse solve: target not finite");
  const Eigen::VectorXd lo = o.lower.size() ? o.lower : Eigen::VectorXd::Constant(k, -1.0);
  const Eigen::VectorXd hi = o.upper.size() ? o.upper : Eigen::VectorXd::Constant(k, 1.0);
  if (lo.size() != k || hi.size() != k || !(lo.array() < hi.array()).all())
    throw std::invalid_argument("inverse solve: bounds must have one entry per factor, lower < upper");
  Problem prob{&model, target, o.anchor.size() ? o.anchor : Eigen::VectorXd(0.5 * (lo + hi)),
               o.regulariser};
  if (prob.anchor.size() != k) throw std::invalid_argument("inverse solve: anchor size");

  const std::vector<double> lov(lo.data(), lo.data() + k), hiv(hi.data(), hi.data() + k);
  const Eigen::MatrixXd starts = start_points(lo, hi, o.n_starts);

  InverseResult res;
  double best_abs = INFINITY;
  std::vector<InverseSolution> hits;
  for (Eigen::Index s = 0; s < starts.rows(); ++s) {
    std::vector<double> x(static_cast<std::size_t>(k));
    for (int j = 0; j < k; ++j) x[static_cast<std::size_t>(j)] = starts(s, j);

    nlopt::opt a(nlopt::LD_LBFGS, static_cast<unsigned>(k));
    a.set_lower_bounds(lov);
    a.set_upper_bounds(hiv);
    a.set_min_objective(penalty_objective, &prob);
    a.set_ftol_abs(1e-30);
    a.set_xtol_rel(1e-12);
    a.set_maxeval(o.max_eval);
    run_local(a, x);
    Eigen::VectorXd xa = as_vec(x);

    auto finish = [&](const Eigen::VectorXd& xx) {
      InverseSolution c;
      c.x = xx;
      c.predicted = model.predict(xx);
      c.residual = c.predicted - target;
      c.distance = (xx - prob.anchor).norm();
      return c;
    };
    const InverseSolution cand = finish(xa);
    if (std::abs(cand.residual) < best_abs) {
      best_abs = std::abs(cand.residual);
      res.closest = cand;
    }
    // Only a start that came near the level set is worth polishing.
    Eigen::VectorXd xp = xa;
    project(prob, xp, lo, hi, 0.1 * o.hit_tol);
    if (std::abs(model.predict(xp) - target) > 1e-6 * (1.0 + std::abs(target))) continue;

    std::vector<double> xb(xp.data(), xp.data() + k);
    nlopt::opt b(nlopt::LD_SLSQP, static_cast<unsigned>(k));
    b.set_lower_bounds(lov);
    b.set_upper_bounds(hiv);
    b.set_min_objective(distance_objective, &prob);
    b.add_equality_constraint(level_constraint, &prob, 0.1 * o.hit_tol);
    b.set_xtol_rel(1e-13);
    b.set_ftol_abs(1e-16);
    b.set_maxeval(o.max_eval);
    run_local(b, xb);
    Eigen::VectorXd xs = as_vec(xb);
    project(prob, xs, lo, hi, 0.1 * o.hit_tol);
    InverseSolution polished = finish(xs);
    if (std::abs(polished.residual) > o.hit_tol) {
      project(prob, xp, lo, hi, 0.1 * o.hit_tol);
      polished = finish(xp);  // fall back to the relaxed point
    }
    if (std::abs(polished.residual) <= o.hit_tol) hits.push_back(polished);
  }

  std::sort(hits.begin(), hits.end(),
            [](const auto& a, const auto& b) { return a.distance < b.distance; });
  for (const auto& h : hits) {
    bool dup = false;
    for (const auto& s : res.solutions)
      if ((s.x - h.x).cwiseAbs().maxCoeff() < o.dedup_tol) {
        dup = true;
        break;
      }
    if (!dup) res.solutions.push_back(h);
  }
  if (!res.solutions.empty()) res.closest = res.solutions.front();
  return res;
}

}  // namespace calibration
