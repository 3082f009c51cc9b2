#include "calibration/doe_report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

namespace calibration {

namespace {

using ojson = nlohmann::ordered_json;

ojson num(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

std::vector<std::string> pick_factors(const CsvTable& table, const std::string& response,
                                      const std::vector<std::string>& given) {
  if (response.empty()) throw std::invalid_argument("no response column given");
  (void)table.column_index(response);  // throws naming the columns there are
  std::vector<std::string> f;
  if (given.empty()) {
    for (const auto& h : table.header())
      if (h != response) f.push_back(h);
  } else {
    for (const auto& g : given) {
      (void)table.column_index(g);
      if (g == response)
        throw std::invalid_argument("column '" + g + "' is both the response and a factor");
      if (std::find(f.begin(), f.end(), g) != f.end())
        throw std::invalid_argument("factor '" + g + "' listed twice");
      f.push_back(g);
    }
  }
  if (f.empty()) throw std::invalid_argument("no factor columns besides the response");
  return f;
}

}  // namespace

std::vector<std::string> split_list(const std::string& list) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = list.find(',', pos);
    std::string item = list.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    const auto b = item.find_first_not_of(" \t");
    const auto e = item.find_last_not_of(" \t");
    item = b == std::string::npos ? std::string() : item.substr(b, e - b + 1);
    if (item.empty()) throw std::invalid_argument("empty item in list '" + list + "'");
    out.push_back(item);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

ScreeningResult run_screen(const CsvTable& table, const ScreenRequest& req) {
  if (req.dummies.empty())
    throw std::invalid_argument("screening needs at least one dummy column (--dummies)");
  std::vector<std::string> cols = pick_factors(table, req.response, req.factors);
  for (const auto& d : req.dummies) {
    (void)table.column_index(d);
    if (std::find(cols.begin(), cols.end(), d) == cols.end())
      throw std::invalid_argument("dummy column '" + d + "' is not among the factor columns");
  }
  return screen_two_level(table.numeric_columns(cols), table.numeric_column(req.response), cols,
                          req.dummies, req.alpha);
}

FitResult run_fit(const CsvTable& table, const FitRequest& req) {
  const std::vector<std::string> cols = pick_factors(table, req.response, req.factors);
  Eigen::MatrixXd x = table.numeric_columns(cols);
  for (const auto& c : req.coding) {
    validate(c);
    const auto it = std::find(cols.begin(), cols.end(), c.name);
    if (it == cols.end())
      throw std::invalid_argument("coding given for '" + c.name + "', which is not a factor column");
    const auto j = static_cast<Eigen::Index>(it - cols.begin());
    for (Eigen::Index i = 0; i < x.rows(); ++i) x(i, j) = c.to_coded(x(i, j));
  }
  return fit_polynomial(x, table.numeric_column(req.response), req.model, cols);
}

ojson screen_to_json(const ScreeningResult& r, const ScreenRequest& req) {
  ojson j;
  j["response"] = req.response;
  j["alpha"] = r.alpha;
  j["mean"] = num(r.mean);
  j["effect_std_error"] = num(r.effect_std_error);
  j["df"] = r.df;
  auto block = [](const std::vector<EffectStats>& v, bool with_sig) {
    ojson o = ojson::object();
    for (const auto& e : v) {
      ojson x;
      x["effect"] = num(e.effect);
      x["coefficient"] = num(e.coefficient);
      x["t"] = num(e.t);
      x["p"] = num(e.p);
      if (with_sig) x["significant"] = e.significant;
      o[e.name] = x;
    }
    return o;
  };
  j["factors"] = block(r.factors, true);
  j["dummies"] = block(r.dummies, false);
  ojson sig = ojson::array();
  for (const auto& e : r.factors)
    if (e.significant) sig.push_back(e.name);
  j["significant"] = sig;
  return j;
}

ojson fit_to_json(const FitResult& f, const FitRequest& req) {
  ojson j;
  j["response"] = req.response;
  j["model"] = to_string(req.model);
  j["n"] = f.n;
  ojson factors = ojson::array();
  for (const auto& name : f.model.factor_names) {
    ojson x;
    x["name"] = name;
    const auto it = std::find_if(req.coding.begin(), req.coding.end(),
                                 [&](const FactorCoding& c) { return c.name == name; });
    if (it != req.coding.end()) {
      x["centre"] = it->centre;
      x["half_range"] = it->half_range;
    } else {
      x["centre"] = 0.0;
      x["half_range"] = 1.0;  // data were already coded
    }
    factors.push_back(x);
  }
  j["factors"] = factors;
  ojson coef = ojson::object(), pmap = ojson::object(), terms = ojson::object();
  for (const auto& t : f.terms) {
    coef[t.name] = num(t.coefficient);
    pmap[t.name] = num(t.p);
    ojson x;
    x["coefficient"] = num(t.coefficient);
    x["std_error"] = num(t.std_error);
    x["t"] = num(t.t);
    x["F"] = num(t.F);
    x["p"] = num(t.p);
    x["ss"] = num(t.ss_partial);
    terms[t.name] = x;
  }
  j["coefficients"] = coef;
  j["r2"] = num(f.r2);
  j["adj_r2"] = num(f.adj_r2);
  j["pred_r2"] = num(f.pred_r2);
  j["press"] = num(f.press);
  j["model_F"] = num(f.model_F);
  j["model_p"] = num(f.model_p);
  j["df_model"] = f.df_model;
  j["df_residual"] = f.df_residual;
  j["ss_model"] = num(f.ss_model);
  j["ss_residual"] = num(f.ss_residual);
  j["ss_total"] = num(f.ss_total);
  j["mse"] = num(f.mse);
  if (f.lack_of_fit) {
    const auto& l = *f.lack_of_fit;
    j["lack_of_fit_F"] = num(l.F);
    j["lack_of_fit_p"] = num(l.p);
    j["lack_of_fit"] = {{"df_lack_of_fit", l.df_lack_of_fit},
                        {"df_pure_error", l.df_pure_error},
                        {"ss_lack_of_fit", num(l.ss_lack_of_fit)},
                        {"ss_pure_error", num(l.ss_pure_error)}};
  } else {
    j["lack_of_fit_F"] = nullptr;
    j["lack_of_fit_p"] = nullptr;
    j["lack_of_fit"] = nullptr;
  }
  j["p"] = pmap;
  j["terms"] = terms;
  return j;
}

void write_json_atomic(const std::filesystem::path& dir, const std::string& name,
                       const ojson& j) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create output folder " + dir.string() + ": " + ec.message());
  const auto final_path = dir / name;
  const auto tmp = dir / ("." + name + ".tmp." + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << j.dump(2) << '\n';
    out.flush();
    if (!out) {
      out.close();
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("error while writing " + tmp.string());
    }
  }
  std::filesystem::rename(tmp, final_path, ec);
  if (ec) {
    std::error_code ec2;
    std::filesystem::remove(tmp, ec2);
    throw std::runtime_error("cannot move " + tmp.string() + " to " + final_path.string() + ": " +
                             ec.message());
  }
}

}  // namespace calibration
