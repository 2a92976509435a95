#include "batch_command.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "galileo/core/config.hpp"
#include "galileo/core/error.hpp"
#include "galileo/core/output.hpp"

namespace galileo::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A scalar as YAML text that reads back as itself: plain where it is a number or a word,
// else double-quoted.
std::string yaml_scalar(const std::string& text) {
  bool plain = !text.empty();
  for (const char c : text)
    plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' ||
                      c == '-' || c == '+' || c == '/');
  if (plain) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// A value of the sweep file as flow YAML, for `--set KEY=VALUE`.
std::string flow_yaml(const Config& c) {
  if (c.is_null()) return "null";
  if (c.is_scalar()) return yaml_scalar(c.as_string());
  std::string out = c.is_map() ? "{" : "[";
  if (c.is_map()) {
    const std::vector<std::string> keys = c.keys();
    for (std::size_t i = 0; i < keys.size(); ++i)
      out += (i ? ", " : "") + yaml_scalar(keys[i]) + ": " + flow_yaml(c.at(keys[i]));
  } else {
    for (std::size_t i = 0; i < c.size(); ++i) out += (i ? ", " : "") + flow_yaml(c[i]);
  }
  c.mark_used();
  return out + (c.is_map() ? "}" : "]");
}

// A batch's folder holds a few files per case; beyond this many, split the sweep.
constexpr std::size_t kMaxCases = 1000000;

std::string case_id(std::size_t i, std::size_t count) {
  std::string s = std::to_string(i);
  const std::size_t width = std::max<std::size_t>(4, std::to_string(count - 1).size());
  return std::string(width - std::min(width, s.size()), '0') + s;
}

std::string host_name() {
  char buf[256] = {};
  gethostname(buf, sizeof buf - 1);
  return buf;
}

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("cannot find the galileo executable (/proc/self/exe): " + ec.message());
  return p.string();
}

bool converged(const std::string& status) { return status == "success" || status == "acceptable"; }

// Where a batch keeps its files.
struct Layout {
  fs::path dir;
  fs::path cases() const { return dir / "cases"; }
  fs::path case_dir(const BatchCase& c) const { return cases() / c.id; }
  fs::path log(const BatchCase& c) const { return dir / "logs" / (c.id + ".log"); }
  fs::path record(const BatchCase& c) const { return dir / "records" / (c.id + ".json"); }
};

std::string cases_json(const std::vector<BatchCase>& cases) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const BatchCase& c : cases)
    j.push_back({{"id", c.id}, {"problem", c.problem}, {"overrides", c.overrides}});
  return j.dump(2) + "\n";
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

// The last non-empty line of a log (a refused case's message).
std::string last_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

// Runs `galileo solve` on case c (from the solution of `from`, if given) into its folder, its
// output into its log; SIGINT to it once `interrupt` is set. The solve dies with this
// process (PR_SET_PDEATHSIG: a killed rank leaves no solve writing behind it). Returns the
// wait status.
int solve_case(const Layout& at, const BatchCase& c, const BatchCase* from,
               const std::atomic<bool>* interrupt) {
  std::vector<std::string> args{self_executable(),       "solve",  c.problem, "--out",
                                at.case_dir(c).string(), "--quiet"};
  if (from != nullptr) {
    args.push_back("--guess");
    args.push_back(at.case_dir(*from).string());
  }
  for (const std::string& o : c.overrides) {
    args.push_back("--set");
    args.push_back(o);
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string tmp = at.log(c).string() + ".partial";
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw Error(std::string("cannot start a solve: ") + std::strerror(errno));
  if (pid == 0) {  // only async-signal-safe calls until exec
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    const int log = open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int none = open("/dev/null", O_RDONLY);
    if (log < 0 || none < 0) _exit(127);
    dup2(log, 1);
    dup2(log, 2);
    dup2(none, 0);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  bool stopped = false;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (!stopped && interrupt != nullptr && interrupt->load()) {
      kill(pid, SIGINT);
      stopped = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::error_code ec;
  fs::rename(tmp, at.log(c), ec);
  return status;
}

// The case's record from how its process ended and the summary it wrote.
nlohmann::ordered_json case_record(const Layout& at, const BatchCase& c, const BatchCase* from,
                                   int wait_status, double wall) {
  nlohmann::ordered_json r;
  r["id"] = c.id;
  r["problem"] = c.problem;
  r["overrides"] = c.overrides;
  const nlohmann::json summary = read_json(at.case_dir(c) / "summary.json");
  const int code = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : -1;
  std::string status, message;
  if (WIFSIGNALED(wait_status)) {
    status = "crashed";
    message = "the solve ended on signal " + std::to_string(WTERMSIG(wait_status));
  } else if (summary.is_object()) {
    status = summary.value("status", "failure");
    message = summary.value("message", "");
  } else if (code == 2) {
    status = "error";
    message = last_line(at.log(c));
    const std::string prefix = "galileo: error: ";
    if (message.rfind(prefix, 0) == 0) message.erase(0, prefix.size());
  } else if (code == 3) {
    status = "out_of_memory";
    message = last_line(at.log(c));
  } else {
    status = code >= 128 ? "interrupted" : "failure";
    message = "exit code " + std::to_string(code) + ": " + last_line(at.log(c));
  }
  r["status"] = status;
  r["message"] = message;
  auto number = [&](const char* key) -> nlohmann::json {
    return summary.is_object() && summary.contains(key) ? summary[key] : nlohmann::json();
  };
  r["objective"] = number("objective");
  r["iterations"] = number("iterations");
  r["max_constraint_violation"] = number("max_constraint_violation");
  r["solve_time_s"] = number("wall_time_s");
  r["wall_time_s"] = wall;
  r["warm_start_from"] = from != nullptr ? nlohmann::ordered_json(from->id) : nullptr;
  r["exit_code"] = code;
  r["rank"] = batch_rank();
  r["host"] = host_name();
  return r;
}

// A case's recorded status, or "" when it has no record.
std::string recorded_status(const Layout& at, const BatchCase& c) {
  const nlohmann::json r = read_json(at.record(c));
  return r.is_object() ? r.value("status", "") : "";
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (const char ch : s) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

std::string csv_value(const nlohmann::json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return csv_field(v.get<std::string>());
  return v.dump();
}

// results.csv and results.json from the records, a case without one as `not_run`; returns
// the counts by status.
std::map<std::string, int> write_results(const Layout& at, const std::vector<BatchCase>& cases) {
  nlohmann::ordered_json all = nlohmann::ordered_json::array();
  std::map<std::string, int> counts;
  std::ostringstream csv;
  const char* const columns[] = {"id",
                                 "problem",
                                 "overrides",
                                 "status",
                                 "objective",
                                 "iterations",
                                 "max_constraint_violation",
                                 "solve_time_s",
                                 "wall_time_s",
                                 "rank",
                                 "host",
                                 "message"};
  for (std::size_t k = 0; k < std::size(columns); ++k) csv << (k ? "," : "") << columns[k];
  csv << '\n';
  for (const BatchCase& c : cases) {
    nlohmann::ordered_json r = read_json(at.record(c));
    if (!r.is_object()) {
      r = nlohmann::ordered_json::object();
      r["id"] = c.id;
      r["problem"] = c.problem;
      r["overrides"] = c.overrides;
      r["status"] = "not_run";
    }
    ++counts[r.value("status", "")];
    for (std::size_t k = 0; k < std::size(columns); ++k) {
      const std::string key = columns[k];
      csv << (k ? "," : "");
      if (key == "overrides") {
        std::string joined;
        for (const auto& o : r["overrides"])
          joined += (joined.empty() ? "" : " ") + o.get<std::string>();
        csv << csv_field(joined);
      } else if (r.contains(key)) {
        csv << csv_value(r[key]);
      }
    }
    csv << '\n';
    all.push_back(r);
  }
  write_file_atomically((at.dir / "results.csv").string(), csv.str());
  write_file_atomically((at.dir / "results.json").string(), all.dump(2) + "\n");
  return counts;
}

// The cases done (run, whatever their status) and those of them not converged.
struct Tally {
  int done = 0, not_converged = 0;
};
Tally tally(const std::map<std::string, int>& counts) {
  Tally t;
  for (const auto& [status, n] : counts) {
    if (status == "not_run") continue;
    t.done += n;
    if (!converged(status)) t.not_converged += n;
  }
  return t;
}

std::string format_seconds(double s) {
  char buf[32];
  if (s < 120)
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  else
    std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  return buf;
}

int print_status(const Layout& at) {
  const nlohmann::json cases = read_json(at.dir / "cases.json");
  if (!cases.is_array())
    throw Error("'" + at.dir.string() + "' is not a galileo batch folder (no cases.json)");
  std::vector<BatchCase> list;
  for (const auto& c : cases) {
    BatchCase b;
    b.id = c.value("id", "");
    b.problem = c.value("problem", "");
    b.overrides = c.value("overrides", std::vector<std::string>{});
    list.push_back(std::move(b));
  }
  const std::map<std::string, int> counts = write_results(at, list);
  const Tally t = tally(counts);
  std::printf("%s: %d of %zu cases done, %d not converged\n", at.dir.string().c_str(), t.done,
              list.size(), t.not_converged);
  for (const auto& [status, n] : counts) std::printf("  %-18s %d\n", status.c_str(), n);
  std::printf("results: %s\n", (at.dir / "results.csv").string().c_str());
  return 0;
}

// The finished case of i's group nearest to it on the grid (L1 in the axes' indices; the
// first of equals), or -1.
long long nearest_finished(const std::vector<BatchCase>& cases, const std::vector<char>& finished,
                           std::size_t i) {
  long long best = -1;
  int best_distance = 0;
  for (std::size_t j = 0; j < cases.size(); ++j) {
    if (!finished[j] || j == i || cases[j].group != cases[i].group) continue;
    int d = 0;
    for (std::size_t a = 0; a < cases[i].point.size(); ++a)
      d += std::abs(cases[i].point[a] - cases[j].point[a]);
    if (best < 0 || d < best_distance) best = static_cast<long long>(j), best_distance = d;
  }
  return best;
}

}  // namespace

bool run_cases_here(const std::vector<std::size_t>& todo, const CaseHooks& hooks,
                    const std::atomic<bool>* interrupt) {
  for (std::size_t i : todo) {
    if (interrupt != nullptr && interrupt->load()) break;
    hooks.done(i, hooks.run(i, hooks.pick(i)));
  }
  return true;
}

Sweep read_sweep(const std::string& sweep_file) {
  const Config root = Config::from_yaml_file(sweep_file);
  if (!root.is_map())
    root.fail("a sweep file is a map with 'problem' (or 'problems'), 'grid' and 'cases'");
  const fs::path base = fs::absolute(sweep_file).parent_path();
  std::vector<std::string> problems;
  const Config* one = root.find("problem");
  const Config* many = root.find("problems");
  if ((one == nullptr) == (many == nullptr))
    root.fail("give either 'problem' (a problem file) or 'problems' (a list of them)");
  for (const std::string& p :
       one ? std::vector<std::string>{one->as_string()} : many->as_strings()) {
    const fs::path path = fs::path(p).is_relative() ? base / p : fs::path(p);
    if (!fs::is_regular_file(path))
      (one ? *one : *many).fail("no problem file '" + path.string() + "'");
    problems.push_back(path.lexically_normal().string());
  }
  if (problems.empty()) many->fail("'problems' lists no file");
  // Overrides every case gets, then the grid's product, then the list of cases.
  std::vector<std::string> common;
  if (const Config* s = root.find("set")) {
    if (!s->is_map()) s->fail("'set' is a map from key paths to values");
    for (const std::string& k : s->keys()) common.push_back(k + "=" + flow_yaml(s->at(k)));
  }
  Sweep sweep;
  if (const Config* w = root.find("warm_start")) {
    const std::string v = w->as_string();
    if (v != "none" && v != "nearest") w->fail("warm_start is none or nearest, got '" + v + "'");
    sweep.warm_start_nearest = v == "nearest";
  }
  std::vector<std::vector<std::string>> points{{}};
  std::vector<std::vector<int>> indices{{}};
  if (const Config* g = root.find("grid")) {
    if (!g->is_map()) g->fail("'grid' is a map from key paths to lists of values");
    for (const std::string& k : g->keys()) {
      const Config& values = g->at(k);
      if (!values.is_sequence() || values.size() == 0)
        values.fail("a grid key takes a non-empty list of values");
      if (points.size() * values.size() > kMaxCases)  // before the product is made
        values.fail("the grid has more than " + std::to_string(kMaxCases) +
                    " points: split the sweep into several batches");
      std::vector<std::vector<std::string>> next;
      std::vector<std::vector<int>> next_indices;
      for (std::size_t p = 0; p < points.size(); ++p)
        for (std::size_t i = 0; i < values.size(); ++i) {
          next.push_back(points[p]);
          next.back().push_back(k + "=" + flow_yaml(values[i]));
          next_indices.push_back(indices[p]);
          next_indices.back().push_back(static_cast<int>(i));
        }
      points = std::move(next);
      indices = std::move(next_indices);
    }
  }
  std::vector<std::vector<std::string>> listed{{}};
  if (const Config* cs = root.find("cases")) {
    if (!cs->is_sequence() || cs->size() == 0) cs->fail("'cases' is a non-empty list of maps");
    listed.clear();
    for (std::size_t i = 0; i < cs->size(); ++i) {
      const Config& c = (*cs)[i];
      if (!c.is_map()) c.fail("a case is a map from key paths to values");
      std::vector<std::string> o;
      for (const std::string& k : c.keys()) o.push_back(k + "=" + flow_yaml(c.at(k)));
      listed.push_back(o);
    }
  }
  root.check_all_used();
  std::vector<BatchCase>& out = sweep.cases;
  const std::size_t count = problems.size() * points.size() * listed.size();
  if (count > kMaxCases)
    root.fail("the sweep has " + std::to_string(count) + " cases, more than " +
              std::to_string(kMaxCases) + ": split it into several batches");
  for (std::size_t p = 0; p < problems.size(); ++p)
    for (std::size_t g = 0; g < points.size(); ++g)
      for (std::size_t l = 0; l < listed.size(); ++l) {
        BatchCase c;
        c.id = case_id(out.size(), count);
        c.problem = problems[p];
        c.overrides = common;
        c.overrides.insert(c.overrides.end(), points[g].begin(), points[g].end());
        c.overrides.insert(c.overrides.end(), listed[l].begin(), listed[l].end());
        c.group = static_cast<int>(p * listed.size() + l);
        c.point = indices[g];
        out.push_back(std::move(c));
      }
  return sweep;
}

namespace {

// Rank 0 lays the folder out (the others see it once a case is handed to them) and checks a
// resumed batch is the same sweep.
void lay_out(const Layout& at, const std::vector<BatchCase>& cases) {
  const fs::path known = at.dir / "cases.json";
  std::error_code ec;
  if (fs::is_directory(at.dir) && !fs::is_empty(at.dir, ec) && !fs::exists(known))
    throw Error("'" + at.dir.string() +
                "' is neither empty nor a galileo batch folder (no cases.json): give a new "
                "or empty --out");
  make_output_dir(at.dir.string());
  for (const char* sub : {"cases", "logs", "records"}) make_output_dir((at.dir / sub).string());
  const std::string listing = cases_json(cases);
  if (fs::exists(known)) {
    std::ifstream in(known);
    const std::string before((std::istreambuf_iterator<char>(in)), {});
    if (before != listing)
      throw Error("'" + at.dir.string() +
                  "' holds another sweep's cases (cases.json differs): resume it with the "
                  "same sweep file, or give another --out");
  } else {
    write_file_atomically(known.string(), listing);
  }
}

}  // namespace

int run_batch(const BatchArgs& args) {
  const Layout at{args.out};
  if (args.status) return print_status(at);
  const bool lead = batch_rank() == 0;
  Sweep sweep;
  try {
    sweep = read_sweep(args.sweep);
    if (lead) lay_out(at, sweep.cases);
  } catch (const Error& e) {
    // Every rank reads the sweep; rank 0 alone says what is wrong and ends the job.
    if (!lead) return 2;
    if (batch_size() > 1) {
      std::fprintf(stderr, "galileo: error: %s\n", e.what());
      abort_batch(2);
    }
    throw;
  }
  const std::vector<BatchCase>& cases = sweep.cases;
  std::vector<std::size_t> todo;
  std::vector<char> finished(cases.size(), 0);  // rank 0's: converged, to start others from
  for (std::size_t i = 0; i < cases.size(); ++i) {
    finished[i] = converged(recorded_status(at, cases[i]));
    if (!finished[i]) todo.push_back(i);
  }
  if (lead && !args.quiet)
    std::printf("galileo batch: %zu cases, %zu to solve (%zu done before), %d rank(s)\n",
                cases.size(), todo.size(), cases.size() - todo.size(), batch_size());
  const Clock::time_point start = Clock::now();
  std::size_t ended = 0, failures = 0;
  CaseHooks hooks;
  hooks.run = [&](std::size_t i, long long from) {
    const BatchCase& c = cases[i];
    const BatchCase* start_from = from >= 0 ? &cases[static_cast<std::size_t>(from)] : nullptr;
    std::error_code ec;
    fs::remove_all(at.case_dir(c), ec);  // an earlier unfinished attempt
    const Clock::time_point t0 = Clock::now();
    const int wait = solve_case(at, c, start_from, args.interrupt);
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    const nlohmann::ordered_json r = case_record(at, c, start_from, wait, wall);
    write_file_atomically(at.record(c).string(), r.dump(2) + "\n");
    return r.value("status", std::string("failure"));
  };
  hooks.pick = [&](std::size_t i) {
    return sweep.warm_start_nearest ? nearest_finished(cases, finished, i) : -1;
  };
  hooks.done = [&](std::size_t i, const std::string& status) {
    finished[i] = converged(status);
    ++ended;
    if (!finished[i]) ++failures;
    if (args.quiet) return;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    const double left = elapsed / ended * (todo.size() - ended);
    std::printf("[%zu/%zu] case %s: %s (%zu not converged; %s left)\n", ended, todo.size(),
                cases[i].id.c_str(), status.c_str(), failures, format_seconds(left).c_str());
    std::fflush(stdout);
  };
  const bool ok = run_cases(todo, hooks, args.interrupt);
  if (!ok) return 0;  // a rank other than 0: rank 0 reports
  const Tally t = tally(write_results(at, cases));
  if (!args.quiet)
    std::printf("galileo batch: %d of %zu cases done, %d not converged; %s\n", t.done, cases.size(),
                t.not_converged, (at.dir / "results.csv").string().c_str());
  if (args.interrupt != nullptr && args.interrupt->load()) return 130;
  return t.not_converged == 0 && t.done == static_cast<int>(cases.size()) ? 0 : 1;
}

}  // namespace galileo::app
