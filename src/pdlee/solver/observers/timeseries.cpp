// timeseries.csv: one line per row, the columns of the column table (columns.cpp).
#include <fstream>

#include "pdlee/core/error.hpp"
#include "pdlee/solver/observers/observer.hpp"

namespace pdlee {

namespace {

class TimeSeries : public Observer {
 public:
  void start(Run& run) override {
    path_ = run.dir + "/timeseries.csv";
    csv_.open(path_);
    if (!csv_) throw IoError("cannot write " + path_);
    std::string head;
    for (const auto& c : run.columns) head += (head.empty() ? "" : ",") + c.name;
    csv_ << head << "\n";
  }
  void row(Run& run) override {
    const Sample& s = run.sampler.last_row();
    std::string line;
    for (const auto& c : run.columns) {
      if (!line.empty()) line += ',';
      line += c.text(c.value(s));
    }
    csv_ << line << "\n";
    csv_.flush();  // complete rows on disk whenever the run stops
  }
  void finish(Run& run) override { run.files.push_back({"series", path_, ""}); }
  void summarize(const Run&, nlohmann::ordered_json& j) const override {
    j["outputs"]["timeseries"] = "timeseries.csv";
  }

 private:
  std::string path_;
  std::ofstream csv_;
};

}  // namespace

std::unique_ptr<Observer> make_timeseries_observer() { return std::make_unique<TimeSeries>(); }

}  // namespace pdlee
