#include "galileo/qp/ocp_qp_file.hpp"

#include <cstdint>
#include <fstream>
#include <sstream>

#include "galileo/core/error.hpp"

namespace galileo::qp {

namespace {

constexpr const char* kHeader = "galileo ocp_qp 1\n";
// Larger sizes are taken for a damaged file rather than allocated.
constexpr std::int64_t kMaxDimension = 1 << 20;

void put(std::ostream& out, std::int64_t v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof v);
}

template <class Derived>
void put(std::ostream& out, const Eigen::DenseBase<Derived>& m) {
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic> plain = m;  // column-major
  out.write(reinterpret_cast<const char*>(plain.data()),
            static_cast<std::streamsize>(sizeof(double) * plain.size()));
}

// Reads a QP file piece by piece, knowing what is left of it.
class Reader {
 public:
  Reader(std::istream& in, const std::string& name) : in_(in), name_(name) {
    const std::streampos here = in_.tellg();
    in_.seekg(0, std::ios::end);
    left_ = static_cast<std::int64_t>(in_.tellg() - here);
    in_.seekg(here);
  }

  void header() {
    const std::string want = kHeader;
    std::string got(want.size(), '\0');
    if (left_ < static_cast<std::int64_t>(want.size()) ||
        !in_.read(got.data(), static_cast<std::streamsize>(got.size())) || got != want)
      fail("not a QP file (it does not start with 'galileo ocp_qp 1')");
    left_ -= static_cast<std::int64_t>(want.size());
  }

  // A size, at most `most` (why: what bounds it).
  std::int64_t count(const char* what, std::int64_t most, const char* why = "") {
    std::int64_t v = 0;
    take(&v, sizeof v, what);
    if (v < 0 || v > most)
      fail(std::string(what) + " is " + std::to_string(v) + ", outside 0.." + std::to_string(most) +
           why);
    return v;
  }

  template <class M>
  void matrix(M* m, std::int64_t rows, std::int64_t cols, const char* what) {
    m->resize(rows, cols);
    take(m->data(), sizeof(double) * static_cast<std::size_t>(rows * cols), what);
  }

  std::int64_t left() const { return left_; }
  void at(const std::string& where) { where_ = where; }
  [[noreturn]] void fail(const std::string& why) const {
    throw Error(name_ + (where_.empty() ? "" : ", " + where_) + ": " + why);
  }

 private:
  void take(void* to, std::size_t bytes, const char* what) {
    if (static_cast<std::int64_t>(bytes) > left_ ||
        !in_.read(static_cast<char*>(to), static_cast<std::streamsize>(bytes)))
      fail(std::string("the file ends inside ") + what);
    left_ -= static_cast<std::int64_t>(bytes);
  }

  std::istream& in_;
  std::string name_, where_;
  std::int64_t left_ = 0;
};

OcpQpStage read_stage(Reader& r) {
  const std::int64_t nx = r.count("nx", kMaxDimension), nu = r.count("nu", kMaxDimension),
                     ng = r.count("ng", kMaxDimension), nn = r.count("nx_next", kMaxDimension);
  // The numbers this stage needs must be in the file before anything is sized for them.
  const std::int64_t doubles = nx * nx + nu * nx + nu * nu + nx + nu + nn * (nx + nu + 1) +
                               2 * (nx + nu) + ng * (nx + nu + 2);
  if (doubles > r.left() / static_cast<std::int64_t>(sizeof(double)))
    r.fail("the file ends inside the stage (" + std::to_string(doubles) + " numbers announced)");
  OcpQpStage s;
  r.matrix(&s.Q, nx, nx, "Q");
  r.matrix(&s.S, nu, nx, "S");
  r.matrix(&s.R, nu, nu, "R");
  r.matrix(&s.q, nx, 1, "q");
  r.matrix(&s.r, nu, 1, "r");
  r.matrix(&s.A, nn, nx, "A");
  r.matrix(&s.B, nn, nu, "B");
  r.matrix(&s.b, nn, 1, "b");
  r.matrix(&s.lbx, nx, 1, "lbx");
  r.matrix(&s.ubx, nx, 1, "ubx");
  r.matrix(&s.lbu, nu, 1, "lbu");
  r.matrix(&s.ubu, nu, 1, "ubu");
  r.matrix(&s.C, ng, nx, "C");
  r.matrix(&s.D, ng, nu, "D");
  r.matrix(&s.lg, ng, 1, "lg");
  r.matrix(&s.ug, ng, 1, "ug");
  return s;
}

}  // namespace

void write_ocp_qps(std::ostream& out, const std::vector<OcpQp>& qps) {
  out << kHeader;
  put(out, static_cast<std::int64_t>(qps.size()));
  for (const OcpQp& qp : qps) {
    put(out, static_cast<std::int64_t>(qp.stages.size()));
    for (const OcpQpStage& s : qp.stages) {
      for (Eigen::Index n :
           {Eigen::Index{s.nx()}, Eigen::Index{s.nu()}, Eigen::Index{s.ng()}, s.b.size()})
        put(out, static_cast<std::int64_t>(n));
      for (const Eigen::MatrixXd* m : {&s.Q, &s.S, &s.R}) put(out, *m);
      put(out, s.q);
      put(out, s.r);
      put(out, s.A);
      put(out, s.B);
      for (const Eigen::VectorXd* v : {&s.b, &s.lbx, &s.ubx, &s.lbu, &s.ubu}) put(out, *v);
      put(out, s.C);
      put(out, s.D);
      put(out, s.lg);
      put(out, s.ug);
    }
  }
}

std::string ocp_qps_to_string(const std::vector<OcpQp>& qps) {
  std::ostringstream out;
  write_ocp_qps(out, qps);
  return out.str();
}

std::vector<OcpQp> read_ocp_qps(std::istream& in, const std::string& name) {
  Reader r(in, name);
  r.header();
  // Each QP takes at least its stage count's 8 bytes.
  const std::int64_t n = r.count("the number of QPs", r.left() / 8, " (what the file can hold)");
  std::vector<OcpQp> qps(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) {
    r.at("QP " + std::to_string(i));
    const std::int64_t stages =
        r.count("the number of stages", r.left() / 32, " (what the file can hold)");
    for (std::int64_t k = 0; k < stages; ++k) {
      r.at("QP " + std::to_string(i) + " stage " + std::to_string(k));
      qps[i].stages.push_back(read_stage(r));
    }
    r.at("QP " + std::to_string(i));
    if (std::string e = qps[i].check(); !e.empty()) r.fail("invalid QP: " + e);
  }
  r.at("");
  if (r.left() != 0) r.fail(std::to_string(r.left()) + " bytes after the last QP");
  return qps;
}

std::vector<OcpQp> read_ocp_qps_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open the QP file");
  return read_ocp_qps(in, path);
}

}  // namespace galileo::qp
