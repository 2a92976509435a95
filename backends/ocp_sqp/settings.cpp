#include "settings.hpp"

#include <vector>

#include "galileo/core/backend_base.hpp"
#include "galileo/core/error.hpp"
#include "galileo/core/output.hpp"
#include "galileo/qp/ocp_qp_file.hpp"

namespace galileo::ocp_sqp {

bool read_settings(const SolverOptions& o, SqpSettings* s, std::string* error) {
  if (o.hessian == galileo::HessianStrategy::kLimitedMemory) {
    *error = "ocp_sqp has no limited-memory Hessian (use exact or gauss-newton)";
    return false;
  }
  const std::vector<std::string> known = {"qp_max_iterations",  "qp_tolerance", "armijo",
                                          "min_step",           "line_search",  "qp_warm_start",
                                          "qp_eliminate_fixed", "qp_dump",      "qp_dump_count"};
  const auto read = [&](const std::string& key, const Config& v) {
    if (key == "qp_max_iterations") {
      s->qp_max_iterations = v.as_int();
      if (s->qp_max_iterations < 1) v.fail("qp_max_iterations must be at least 1");
    } else if (key == "qp_tolerance") {
      s->qp_tolerance = v.as_double();
      if (!(s->qp_tolerance > 0)) v.fail("qp_tolerance must be positive");
    } else if (key == "armijo") {
      s->armijo = v.as_double();
      if (!(s->armijo > 0 && s->armijo < 0.5)) v.fail("armijo must be in (0, 0.5)");
    } else if (key == "min_step") {
      s->min_step = v.as_double();
      if (!(s->min_step > 0 && s->min_step <= 1)) v.fail("min_step must be in (0, 1]");
    } else if (key == "line_search") {
      s->line_search = v.as_bool();
    } else if (key == "qp_eliminate_fixed") {
      s->eliminate_fixed = v.as_bool();
    } else if (key == "qp_dump") {
      s->qp_dump = v.as_string();
      if (s->qp_dump.empty()) v.fail("qp_dump must name a file");
    } else if (key == "qp_dump_count") {
      s->qp_dump_count = v.as_int();
      if (s->qp_dump_count < 1) v.fail("qp_dump_count must be at least 1");
    } else if (key == "qp_warm_start") {
      const std::string w = v.as_string();
      if (w == "within")
        s->qp_warm_start = SqpSettings::WarmStart::kWithin;
      else if (w == "across")
        s->qp_warm_start = SqpSettings::WarmStart::kAcross;
      else if (w == "none")
        s->qp_warm_start = SqpSettings::WarmStart::kNone;
      else
        v.fail("qp_warm_start is within, across or none, got '" + w + "'");
    } else {
      v.fail("unknown ocp_sqp option '" + key + "'" + galileo::did_you_mean(key, known) +
             " (known: qp_max_iterations, qp_tolerance, armijo, min_step, line_search, "
             "qp_warm_start, qp_eliminate_fixed, qp_dump, qp_dump_count)");
    }
  };
  return galileo::read_backend_options(o, read, error);
}

bool QpDump::add(const qp::OcpQp& qp, const SqpSettings& s, std::string* error) {
  if (s.qp_dump.empty()) return true;
  if (s.qp_dump != path_) {
    qps_.clear();
    path_ = s.qp_dump;
  }
  if (static_cast<int>(qps_.size()) >= s.qp_dump_count) return true;
  qps_.push_back(qp);
  try {
    write_file_atomically(path_, qp::ocp_qps_to_string(qps_));
  } catch (const Error& e) {
    *error = std::string("qp_dump: ") + e.what();
    qps_.clear();
    return false;
  }
  return true;
}

}  // namespace galileo::ocp_sqp
