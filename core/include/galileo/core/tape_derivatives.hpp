#pragma once

// Derivatives of a recorded function z -> F(z) (galileo/core/tape.hpp): its sparsity, a
// compressed seeding for the Hessian of a weighted sum of its outputs, and the sweeps.
//
// A recording has n_in inputs (its first n_in nodes, made by Tape::input in order) and
// n_out outputs (Taped values of the recording, or constants). Matrices are dense and
// row-major: J is n_out x n_in, H is n_in x n_in (both triangles written).

#include <cstdint>
#include <utility>
#include <vector>

#include "galileo/core/export.hpp"
#include "galileo/core/tape.hpp"

namespace galileo {

/// Which inputs each output depends on and which pairs of inputs have a second derivative
/// in some output, from the operations recorded: structural (a product by a value that is 0
/// here still counts), so a pattern holds at every point whose recording has the same
/// operations. Constant outputs depend on nothing.
struct GALILEO_API TapeSparsity {
  int n_in = 0;
  std::vector<std::vector<int>> jacobian;    ///< per output: its inputs, increasing
  std::vector<std::pair<int, int>> hessian;  ///< (r, c) with r >= c, sorted
  /// Nodes that depend on each input: what a forward sweep along it costs; and all nodes.
  std::vector<int> footprint;
  int nodes = 0;
  std::uint64_t hash = 0;  ///< tape_structure_hash of the recording

  /// Adds another pattern's entries (the union over several recordings).
  void merge(const TapeSparsity& other);
  /// Whether every entry of `other` is one of this pattern's.
  bool contains(const TapeSparsity& other) const;
};

GALILEO_API TapeSparsity tape_sparsity(const Tape& tape, int n_in, const Taped* out, int n_out);

/// A hash of what the sparsity depends on (each node's operands and kind, the outputs'
/// nodes): equal hashes mean equal patterns, up to collisions of 64-bit hashes.
GALILEO_API std::uint64_t tape_structure_hash(const Tape& tape, int n_in, const Taped* out,
                                              int n_out);

/// The seeds of one forward-over-reverse sweep, H S, and how H is read off from it: inputs
/// of one colour share a seed column (a greedy star colouring with direct recovery,
/// Gebremedhin, Manne and Pothen, SIAM Review 47(4), 2005), and each entry of the pattern is
/// read from the adjoint tangent of one input in one colour. Inputs without an entry, and
/// those whose entries are all read from their neighbours' columns (the controls a model
/// is linear in), get no seed (colour -1).
struct GALILEO_API HessianSeeds {
  std::vector<int> colour;  ///< per input
  int colours = 0;
  std::vector<std::pair<int, int>> entries;  ///< the pattern (r, c), r >= c
  std::vector<int> read_input, read_colour;  ///< per entry
  /// The Jacobian's forward sweeps: every input in one group, the groups made of inputs of
  /// similar footprint, so that a sweep along light inputs skips the nodes they do not reach
  /// and heavy ones share a sweep (a sweep costs its stride times the nodes it reaches).
  std::vector<std::vector<int>> groups;
  /// Per group, and for the colours: whether the sweep reaches most nodes, so that it visits
  /// every node without asking (a branch per node costs more than the nodes it would skip).
  std::vector<char> group_everywhere;
  bool colours_everywhere = false;
};

GALILEO_API HessianSeeds hessian_seeds(const TapeSparsity& pattern);

/// Buffers of the sweeps, grown on first use and reused: evaluation does not allocate once
/// warm. One per thread.
class GALILEO_API TapeSweeper {
 public:
  /// J of the recording. Returns false when an entry is not finite.
  bool jacobian(const Tape& tape, const HessianSeeds& seeds, const Taped* out, int n_out,
                double* J);
  /// H = d^2/dz^2 sum_r w_r F_r(z) for a recording whose pattern is contained in the one
  /// `seeds` was made from. Returns false when an entry is not finite.
  bool hessian(const Tape& tape, const HessianSeeds& seeds, const Taped* out, int n_out,
               const double* w, double* H);

 private:
  // Forward tangents of `inputs` (one direction each, or their colours with `coloured`),
  // width p, in rows of the stride it returns: tangent_[k * stride + d]; touched_[k] says
  // whether node k has any.
  int forward(const Tape& tape, const HessianSeeds& seeds, const std::vector<int>& inputs,
              bool coloured, int p, bool everywhere);
  std::vector<double> tangent_, adjoint_, adjoint_tangent_;
  std::vector<unsigned char> touched_, adjoint_touched_;
  std::vector<int> direction_;
};

}  // namespace galileo
