// The block of a shard: a run of `items` things in order (a fault study's scenarios, a sweep's γ
// values, a tuning run's starts) split into N contiguous shards for separate processes.
#pragma once

#include <string>
#include <utility>

#include "runtime/common/error.h"

namespace bipedlqr {

/// Shard i of n, 1-based: the contiguous block [⌊(i−1)·items/n⌋, ⌊i·items/n⌋) (the shards tile the
/// items, in order, each of ⌊items/n⌋ or ⌈items/n⌉). `what` names the items in the refusal
/// ("scenarios"). Throws InvalidArgument unless 1 ≤ i ≤ n ≤ items.
inline std::pair<int, int> shard_range(int items, int i, int n, const std::string& what = "items") {
  if (n < 1 || i < 1 || i > n || n > items)
    throw InvalidArgument("shard " + std::to_string(i) + "/" + std::to_string(n) + " of " + std::to_string(items) +
                          " " + what + ": needs 1 ≤ i ≤ N ≤ the " + what);
  // In 64 bits: i·items reaches 10¹² for 10⁶ items in as many shards.
  const auto at = [&](int k) { return static_cast<int>(static_cast<long long>(k) * items / n); };
  return {at(i - 1), at(i)};
}

}  // namespace bipedlqr
