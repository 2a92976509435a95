#pragma once

#include <string>

#include "galileo/core/export.hpp"

namespace galileo {

/// How the transcription differentiates its blocks (`solver.derivatives`, docs/derivatives.md).
enum class DerivativeStrategy {
  /// The default: kTaped.
  kAuto,
  /// Each block's operations recorded on a tape: first derivatives by forward sweeps, the
  /// Hessian of the Lagrangian by one forward-over-reverse sweep over coloured seeds, and the
  /// NLP's sparsity from the recordings (structural zeros are left out of its triplets).
  kTaped,
  /// Forward-over-forward dual numbers on dense blocks, every entry of a block in the NLP's
  /// structure: the reference the taped derivatives are checked and benchmarked against.
  kDenseForward,
};

/// "auto", "taped" or "dense_forward".
GALILEO_API std::string to_string(DerivativeStrategy s);
/// The inverse of to_string; throws Error naming the choices otherwise.
GALILEO_API DerivativeStrategy derivative_strategy_from_string(const std::string& name);
/// kAuto resolved.
inline DerivativeStrategy resolved(DerivativeStrategy s) {
  return s == DerivativeStrategy::kAuto ? DerivativeStrategy::kTaped : s;
}

}  // namespace galileo
