#pragma once
/// \file files.hpp
/// Output files that are either complete or absent.
///
/// Every file ommpc writes (logs, summaries, configurations, reports, figures' scripts) goes
/// through writeFileAtomic: the text is written to a temporary file in the same directory,
/// flushed to the disk, checked, and renamed over the destination. A full disk, a missing
/// permission or a file-size limit gives an IoError naming the file and the system's reason,
/// and leaves no partial file behind (the destination keeps its previous content, if any).
#include <set>
#include <string>

namespace ommpc::io {

/// Writes `text` to `path` atomically (temporary file, fsync, rename). IoError on failure.
void writeFileAtomic(const std::string& path, const std::string& text);

/// Creates `dir` and its parents if needed. IoError when it cannot, or when it exists and is not
/// a directory.
void ensureDirectory(const std::string& dir);

/// Removes `path` if it exists (a stale output of an earlier run). IoError when it exists and
/// cannot be removed.
void removeStale(const std::string& path);

/// A file-name stem made from data (a trajectory's or path's name, a file name): its last path
/// component without a file extension (up to 5 letters and digits after the last dot, one
/// letter at least: "good.csv" → "good", "hover@1.2" → "hover_1_2"), every byte other than
/// [A-Za-z0-9_-] replaced by '_', at most 64 bytes; "unnamed" when nothing is left. Never '.',
/// '..', empty, or containing '/'.
std::string safeFileStem(const std::string& name);

/// Hands out distinct file stems: the first request for a stem gets it unchanged, later ones get
/// "<stem>-2", "<stem>-3", ... (so two trajectories named good.csv in different directories
/// write good.csv and good-2.csv, never one over the other).
class UniqueStems {
 public:
  std::string take(const std::string& stem);

 private:
  std::set<std::string> used_;
};

}  // namespace ommpc::io
