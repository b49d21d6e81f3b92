// A table of samples over time: a strictly increasing time column (seconds), an optional integer
// frame column, and named columns. Numeric cells use NaN for "missing"; text columns (e.g. a
// tracker's "<landmark>_status") hold strings. Columns keep their insertion order, which is the
// order they are written to CSV.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace sagitta {

class TimeSeries {
 public:
  TimeSeries() = default;
  explicit TimeSeries(std::vector<double> time_s, std::vector<long long> frame = {});

  std::size_t rows() const { return time_s_.size(); }
  const std::vector<double>& time_s() const { return time_s_; }
  // Empty when the table has no frame column; otherwise one entry per row.
  const std::vector<long long>& frame() const { return frame_; }
  bool has_frame() const { return !frame_.empty(); }

  // Adds a column; its size must equal rows() and its name must be new (checked).
  void AddColumn(std::string name, std::vector<double> values);
  void AddTextColumn(std::string name, std::vector<std::string> values);

  bool Has(std::string_view name) const;
  bool IsText(std::string_view name) const;
  // Column access; the column must exist (and be of that kind) – checked, a bug otherwise.
  const std::vector<double>& Column(std::string_view name) const;
  std::vector<double>& MutableColumn(std::string_view name);
  const std::vector<std::string>& TextColumn(std::string_view name) const;

  // Names of all columns other than frame and time_s, in order.
  std::vector<std::string> ColumnNames() const;

 private:
  struct Col {
    std::string name;
    bool is_text = false;
    std::vector<double> values;
    std::vector<std::string> text;
  };
  const Col* Find(std::string_view name) const;

  std::vector<double> time_s_;
  std::vector<long long> frame_;
  std::vector<Col> cols_;
};

// v at x, linearly between the samples (t_i, v_i) around it (t increasing): v_i where x = t_i;
// NaN outside [t_0, t_last] or where a neighbour is NaN.
double InterpolateLinear(const std::vector<double>& t, const std::vector<double>& v, double x);

}  // namespace sagitta
