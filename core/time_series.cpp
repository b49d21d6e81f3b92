#include "core/time_series.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "core/error.h"

namespace sagitta {

TimeSeries::TimeSeries(std::vector<double> time_s, std::vector<long long> frame)
    : time_s_(std::move(time_s)), frame_(std::move(frame)) {
  SAGITTA_CHECK(frame_.empty() || frame_.size() == time_s_.size(), "frame ", frame_.size(),
                " vs time ", time_s_.size());
}

const TimeSeries::Col* TimeSeries::Find(std::string_view name) const {
  for (const Col& c : cols_) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

void TimeSeries::AddColumn(std::string name, std::vector<double> values) {
  SAGITTA_CHECK(values.size() == rows(), "column ", name, " has ", values.size(), " rows, table ",
                rows());
  SAGITTA_CHECK(!Has(name) && name != "time_s" && name != "frame", "duplicate column ", name);
  cols_.push_back(Col{std::move(name), false, std::move(values), {}});
}

void TimeSeries::AddTextColumn(std::string name, std::vector<std::string> values) {
  SAGITTA_CHECK(values.size() == rows(), "column ", name, " has ", values.size(), " rows, table ",
                rows());
  SAGITTA_CHECK(!Has(name) && name != "time_s" && name != "frame", "duplicate column ", name);
  cols_.push_back(Col{std::move(name), true, {}, std::move(values)});
}

bool TimeSeries::Has(std::string_view name) const { return Find(name) != nullptr; }

bool TimeSeries::IsText(std::string_view name) const {
  const Col* c = Find(name);
  return c != nullptr && c->is_text;
}

const std::vector<double>& TimeSeries::Column(std::string_view name) const {
  const Col* c = Find(name);
  SAGITTA_CHECK(c != nullptr && !c->is_text, "no numeric column ", name);
  return c->values;
}

std::vector<double>& TimeSeries::MutableColumn(std::string_view name) {
  return const_cast<std::vector<double>&>(std::as_const(*this).Column(name));
}

const std::vector<std::string>& TimeSeries::TextColumn(std::string_view name) const {
  const Col* c = Find(name);
  SAGITTA_CHECK(c != nullptr && c->is_text, "no text column ", name);
  return c->text;
}

std::vector<std::string> TimeSeries::ColumnNames() const {
  std::vector<std::string> names;
  names.reserve(cols_.size());
  for (const Col& c : cols_) names.push_back(c.name);
  return names;
}

double InterpolateLinear(const std::vector<double>& t, const std::vector<double>& v, double x) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (t.empty() || x < t.front() || x > t.back()) return kNaN;
  const auto it = std::lower_bound(t.begin(), t.end(), x);
  const std::size_t i = static_cast<std::size_t>(it - t.begin());
  if (i < t.size() && t[i] == x) return v[i];
  if (i == 0) return kNaN;
  const double a = v[i - 1], b = v[i];
  if (!std::isfinite(a) || !std::isfinite(b)) return kNaN;
  const double w = (x - t[i - 1]) / (t[i] - t[i - 1]);
  return a + w * (b - a);
}

}  // namespace sagitta
