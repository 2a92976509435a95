#pragma once

// The ocp_sqp backend's settings and their reader.
//
// backend_options (all optional; anything else is refused):
//   qp_max_iterations   interior-point iterations per QP (default 50)
//   qp_tolerance        the QP's stationarity, feasibility and complementarity tolerance
//                       (default: a tenth of the SQP's tolerances)
//   armijo              sufficient-decrease factor (default 1e-4)
//   min_step            smallest line-search step before the step is taken anyway (1e-4)
//   line_search         true (default) | false: full steps. With max_iterations 1 this is
//                       the real-time iteration [Diehl, Bock, Schloeder 2005]: one QP per
//                       MPC cycle from the shifted previous solution, its initial value fixed
//                       by the bounds (initial-value embedding)
//   qp_warm_start       within (default) | across | none. within: each QP after a solve's
//                       first starts from the multipliers of the QP before it
//                       (OcpIpm::Options::warm_start; one that fails restarts cold). across:
//                       a solve's first QP too, from the last solve's final one when this
//                       NLP has its stages and sparsity (an MPC's next cycle); a result then
//                       depends on the solve before. none: every QP starts cold
//   qp_eliminate_fixed  true (default) | false. true: the QP's variables fixed by equal
//                       bounds (a swinging foot's force, a standing foot's velocity, the
//                       initial state) are removed before the interior point
//                       (galileo/qp/fixed_variables.hpp); a reduced QP that fails is solved
//                       again whole. false: they stay as regularized equality rows
//   qp_dump             a file: the first qp_dump_count QPs solved (condensed, before the
//                       elimination) are written there in galileo/qp/ocp_qp_file.hpp's format,
//                       the whole file again after each, atomically (for galileo bench --suite
//                       ocp_qp; a diagnostic: it allocates)
//   qp_dump_count       QPs kept in qp_dump (default 20)

#include <string>
#include <vector>

#include "galileo/core/backend.hpp"
#include "galileo/qp/ocp_qp.hpp"

namespace galileo::ocp_sqp {

struct SqpSettings {
  int qp_max_iterations = 50;
  double qp_tolerance = 0.0;  // 0: a tenth of the SQP's
  double armijo = 1e-4;
  double min_step = 1e-4;
  bool line_search = true;
  bool eliminate_fixed = true;
  std::string qp_dump;  // empty: none
  int qp_dump_count = 20;
  enum class WarmStart { kNone, kWithin, kAcross } qp_warm_start = WarmStart::kWithin;
};

/// qp_dump: the first qp_dump_count QPs of a backend's solves, written whole after each.
class QpDump {
 public:
  /// Keeps qp and rewrites the file if s asks for it and the count is not reached; false
  /// with the reason in *error when the file cannot be written.
  bool add(const qp::OcpQp& qp, const SqpSettings& s, std::string* error);

 private:
  std::vector<qp::OcpQp> qps_;
  std::string path_;
};

/// The backend's options into *s (the generic ones are checked by the caller: the base, or
/// prepare()); false with the reason in *error.
bool read_settings(const SolverOptions& o, SqpSettings* s, std::string* error);

}  // namespace galileo::ocp_sqp
