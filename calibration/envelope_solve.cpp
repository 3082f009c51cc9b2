#include "calibration/envelope_solve.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "calibration/inverse.hpp"   // start_points
#include "calibration/local_solve.hpp"

namespace calibration {

namespace {

struct Problem {
  const std::vector<PolynomialModel>* models;
  const std::vector<double>* targets;
  std::vector<double> w;
  Eigen::VectorXd anchor;
  double mu = 0;
};

double sum_of_squares(const Problem& p, const Eigen::VectorXd& x, Eigen::VectorXd* grad) {
  double s = 0;
  if (grad) grad->setZero(x.size());
  for (std::size_t m = 0; m < p.models->size(); ++m) {
    const PolynomialModel& f = (*p.models)[m];
    const double r = f.predict(x) - (*p.targets)[m];
    s += p.w[m] * r * r;
    if (grad) *grad += 2.0 * p.w[m] * r * f.gradient(x);
  }
  return s;
}

double objective(const std::vector<double>& xv, std::vector<double>& grad, void* data) {
  const auto* p = static_cast<const Problem*>(data);
  const Eigen::Map<const Eigen::VectorXd> xm(xv.data(), static_cast<Eigen::Index>(xv.size()));
  const Eigen::VectorXd x = xm;
  Eigen::VectorXd g;
  const double s = sum_of_squares(*p, x, grad.empty() ? nullptr : &g);
  if (!grad.empty()) {
    g += 2.0 * p->mu * (x - p->anchor);
    std::copy(g.data(), g.data() + g.size(), grad.begin());
  }
  return s + p->mu * (x - p->anchor).squaredNorm();
}

// S below this is a hit (a relative miss of 1e-7 at every response): such points tie.
constexpr double kAbsTie = 1e-14;

struct Level {
  const Problem* p;
  double bound;
};

double distance(const std::vector<double>& xv, std::vector<double>& grad, void* data) {
  const auto* p = static_cast<const Problem*>(data);
  double d2 = 0;
  for (std::size_t j = 0; j < xv.size(); ++j) {
    const double d = xv[j] - p->anchor[static_cast<Eigen::Index>(j)];
    d2 += d * d;
    if (!grad.empty()) grad[j] = 2 * d;
  }
  return d2;
}

double level(const std::vector<double>& xv, std::vector<double>& grad, void* data) {
  const auto* l = static_cast<const Level*>(data);
  const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(xv.data(), static_cast<Eigen::Index>(xv.size()));
  Eigen::VectorXd g;
  const double s = sum_of_squares(*l->p, x, grad.empty() ? nullptr : &g);
  if (!grad.empty()) std::copy(g.data(), g.data() + g.size(), grad.begin());
  return s - l->bound;
}

}  // namespace

EnvelopeSolution envelope_solve(const std::vector<PolynomialModel>& models, const std::vector<double>& targets,
                                const EnvelopeOptions& o) {
  if (models.empty()) throw std::invalid_argument("envelope solve: no response models");
  const int k = models.front().factors();
  if (k < 1) throw std::invalid_argument("envelope solve: the models have no factors");
  for (const auto& m : models)
    if (m.factors() != k) throw std::invalid_argument("envelope solve: the models differ in their factors");
  if (targets.size() != models.size()) throw std::invalid_argument("envelope solve: one target per model expected");
  Problem p{&models, &targets, o.weights, {}, o.regulariser};
  if (p.w.empty()) {
    for (double t : targets) {
      if (!std::isfinite(t) || t == 0) throw std::invalid_argument("envelope solve: targets must be finite and non-zero for relative weights");
      p.w.push_back(1.0 / (t * t));
    }
  } else if (p.w.size() != models.size()) {
    throw std::invalid_argument("envelope solve: one weight per model expected");
  }
  for (std::size_t m = 0; m < targets.size(); ++m)
    if (!std::isfinite(targets[m]) || !std::isfinite(p.w[m]) || !(p.w[m] >= 0))
      throw std::invalid_argument("envelope solve: targets must be finite, weights finite and >= 0");
  const Eigen::VectorXd lo = o.lower.size() ? o.lower : Eigen::VectorXd::Constant(k, -1.0);
  const Eigen::VectorXd hi = o.upper.size() ? o.upper : Eigen::VectorXd::Constant(k, 1.0);
  if (lo.size() != k || hi.size() != k || !(lo.array() < hi.array()).all())
    throw std::invalid_argument("envelope solve: bounds must have one entry per factor, lower < upper");
  p.anchor = o.anchor.size() ? o.anchor : Eigen::VectorXd(0.5 * (lo + hi));
  if (p.anchor.size() != k) throw std::invalid_argument("envelope solve: anchor size");

  const Eigen::MatrixXd starts = start_points(lo, hi, o.n_starts);
  const std::vector<double> lov(lo.data(), lo.data() + k), hiv(hi.data(), hi.data() + k);
  Eigen::VectorXd best;
  double best_s = INFINITY, best_d = INFINITY;
  for (Eigen::Index s = 0; s < starts.rows(); ++s) {
    std::vector<double> x(static_cast<std::size_t>(k));
    for (int j = 0; j < k; ++j) x[static_cast<std::size_t>(j)] = starts(s, j);
    nlopt::opt a(nlopt::LD_LBFGS, static_cast<unsigned>(k));
    a.set_lower_bounds(lov);
    a.set_upper_bounds(hiv);
    a.set_min_objective(objective, &p);
    a.set_ftol_abs(1e-30);
    a.set_xtol_rel(1e-12);
    a.set_maxeval(o.max_eval);
    detail::run_local(a, x);
    const Eigen::VectorXd xe = Eigen::Map<const Eigen::VectorXd>(x.data(), k).cwiseMax(lo).cwiseMin(hi);
    const double ss = sum_of_squares(p, xe, nullptr);
    const double d = (xe - p.anchor).norm();
    const double tie = o.tie_tol * best_s + kAbsTie;
    if (ss < best_s - tie || (std::abs(ss - best_s) <= tie && d < best_d)) {
      best = xe;
      best_s = ss;
      best_d = d;
    }
  }
  // A hit (S <= kAbsTie) usually lies on a continuum of hits: polish it to the hit nearest the
  // anchor, by SLSQP from the best, kept only if it is still a hit and nearer. (A miss has an
  // isolated best approach in general, which the pull has already chosen among equals.)
  if (best_s <= kAbsTie) {
    Level lv{&p, kAbsTie};
    std::vector<double> x(best.data(), best.data() + k);
    nlopt::opt b(nlopt::LD_SLSQP, static_cast<unsigned>(k));
    b.set_lower_bounds(lov);
    b.set_upper_bounds(hiv);
    b.set_min_objective(distance, &p);
    b.add_inequality_constraint(level, &lv, 0.0);
    b.set_xtol_rel(1e-12);
    b.set_ftol_abs(1e-18);
    b.set_maxeval(o.max_eval);
    detail::run_local(b, x);
    const Eigen::VectorXd xp = Eigen::Map<const Eigen::VectorXd>(x.data(), k).cwiseMax(lo).cwiseMin(hi);
    const double sp = sum_of_squares(p, xp, nullptr);
    if (sp <= lv.bound && (xp - p.anchor).norm() < best_d) {
      best = xp;
      best_s = sp;
    }
  }
  EnvelopeSolution out;
  out.x = best;
  out.objective = best_s;
  for (std::size_t m = 0; m < models.size(); ++m) {
    const double y = models[m].predict(best);
    out.predicted.push_back(y);
    out.relative_miss.push_back((y - targets[m]) / targets[m]);
    out.worst_relative_miss = std::max(out.worst_relative_miss, std::abs(out.relative_miss.back()));
  }
  for (int j = 0; j < k; ++j)
    out.on_boundary = out.on_boundary || best[j] <= lo[j] + 1e-9 || best[j] >= hi[j] - 1e-9;
  return out;
}

}  // namespace calibration
