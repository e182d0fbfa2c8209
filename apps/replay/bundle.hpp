#pragma once
// The viewer's script, written by apps/embed_replay.cmake from the build's replay.bundle.js as
// chunks of string literals (each below the 64 KiB a compiler must support); no chunks when the
// build had no bundle.
#include <cstddef>

namespace ommpc::app::replay {
extern const char* const kBundleChunks[];
extern const std::size_t kBundleChunkCount;
}  // namespace ommpc::app::replay
