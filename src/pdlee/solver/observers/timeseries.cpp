// timeseries.csv: one line per row, the columns of the column table (columns.cpp).
#include <fstream>

#include "pdlee/core/error.hpp"
#include "pdlee/io/checkpoint.hpp"
#include "pdlee/solver/observers/observer.hpp"

namespace pdlee {

namespace {

class TimeSeries : public Observer {
 public:
  void start(Run& run) override {
    path_ = run.dir + "/timeseries.csv";
    csv_.create(path_);
    std::string head;
    for (const auto& c : run.columns) head += (head.empty() ? "" : ",") + c.name;
    csv_.out() << head << "\n";
  }
  void row(Run& run) override {
    const Sample& s = run.sampler.last_row();
    std::string line;
    for (const auto& c : run.columns) {
      if (!line.empty()) line += ',';
      line += c.text(c.value(s));
    }
    csv_.out() << line << "\n";
    csv_.out().flush();  // complete rows on disk whenever the run stops
  }
  void finish(Run& run) override { run.files.push_back({"series", path_, ""}); }
  void state(Run& run, StateArchive& a) override {
    a.tag("timeseries");
    uint64_t size = csv_.durable_size();
    a(size);
    if (!a.reading()) return;
    path_ = run.dir + "/timeseries.csv";
    csv_.reopen_at(path_, size);
  }
  void summarize(const Run&, nlohmann::ordered_json& j) const override {
    j["outputs"]["timeseries"] = "timeseries.csv";
  }

 private:
  std::string path_;
  ResumableFile csv_;
};

}  // namespace

std::unique_ptr<Observer> make_timeseries_observer() { return std::make_unique<TimeSeries>(); }

}  // namespace pdlee
