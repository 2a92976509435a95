#pragma once

// A file of stage QPs (ocp_qp.hpp): what ocp_sqp's `qp_dump` writes and `galileo bench
// --suite ocp_qp` reads. Binary, the machine's byte order (little-endian on every platform
// Galileo builds for), exact:
//
//   the line "galileo ocp_qp 1\n"                       (format and version)
//   int64 count                                         QPs that follow
//   per QP:   int64 stages
//     per stage: int64 nx, nu, ng, nx_next              (nx_next 0 at the last stage)
//                double Q (nx x nx), S (nu x nx), R (nu x nu), q (nx), r (nu),
//                       A (nx_next x nx), B (nx_next x nu), b (nx_next),
//                       lbx, ubx (nx), lbu, ubu (nu), C (ng x nx), D (ng x nu), lg, ug (ng)
//
// matrices column-major; absent sides are +-infinity. Reading checks the header, every size
// against what is left of the file and each QP with OcpQp::check().

#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "galileo/qp/ocp_qp.hpp"

namespace galileo::qp {

void write_ocp_qps(std::ostream& out, const std::vector<OcpQp>& qps);
std::string ocp_qps_to_string(const std::vector<OcpQp>& qps);

/// The QPs of `in`; `name` (a path) says where in an error. Throws galileo::Error on a
/// file that is not one of these, is cut short, or holds an invalid QP.
std::vector<OcpQp> read_ocp_qps(std::istream& in, const std::string& name);
std::vector<OcpQp> read_ocp_qps_file(const std::string& path);

}  // namespace galileo::qp
