#pragma once
/// @file
/// Safe output: what a command writes can never destroy its inputs or a user's own files, and
/// a failed, interrupted or killed run leaves the previous outputs as they were.
///
/// - Every output is staged beside its destination (hidden `.NAME.sightline-tmp.PID.N@HOST`) and
///   moved into place by one rename when complete. Several outputs of one command are committed
///   together by an OutputTransaction: a journal lists them before the first rename, so a run
///   killed between renames is completed by the next run that writes into the same folder.
/// - Staged files and journals left by killed runs (their process is gone) are cleaned, or
///   completed, by the next run on the same machine that stages an output in the same folder
///   (on a shared file system another machine's are left alone).
/// - A file output replaces only a regular file, keeping its permissions; a link is followed and
///   its target replaced. Device nodes, FIFOs, sockets and folders are refused.
/// - A folder output replaces only a folder that passes the caller's check (a folder of the same
///   kind that sightline wrote, or an empty one), and is swapped in with one rename.

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace sightline {

namespace detail {
/// One output of an OutputTransaction: where it is staged, where it goes, where what it replaces
/// is kept until the commit is done (empty: nothing to keep).
struct StagedOutput {
  std::filesystem::path staged, destination, backup;
  bool folder = false;
};
}  // namespace detail

/// Calls `write` with a stream to a temporary file next to `path`, then renames it to `path`.
/// If `write` throws or the stream fails, the temporary file is removed and FileError (or the
/// exception of `write`) propagates.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write);

/// Throws InputError when `output` exists and is not a regular file (or a link to one), FileError
/// when its folder does not exist.
void check_file_output(const std::filesystem::path& output);

/// Throws InputError naming both paths when an output is the same file or folder as an input, or
/// one lies inside the other (links resolved). Empty paths are skipped.
void check_outputs_distinct(const std::vector<std::filesystem::path>& inputs,
                            const std::vector<std::filesystem::path>& outputs);

/// Throws InputError unless `dir` is absent, an empty folder, or a folder whose every entry
/// (walked recursively; path relative to `dir`, and whether it is a folder) `ours` accepts.
/// `kind` names the folder in the message ("scene folder").
void check_replaceable_folder(const std::filesystem::path& dir, const std::string& kind,
                              const std::function<bool(const std::filesystem::path&, bool)>& ours);

/// Completes the commits of killed runs journalled in `dir` and removes the files and folders
/// staged there by runs whose process is gone. Called by OutputTransaction for every folder it
/// stages into; harmless when there is nothing to do.
void recover_outputs(const std::filesystem::path& dir);

/// The outputs of one command, committed all or nothing.
class OutputTransaction {
 public:
  OutputTransaction() = default;
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;
  /// Removes whatever was staged and not committed.
  ~OutputTransaction();

  /// Stages `write`'s output for the file `destination`.
  void write(const std::filesystem::path& destination,
             const std::function<void(std::ostream&)>& write);
  /// Calls `writer` with the staged path that stands for `destination` (for writers that take a
  /// file name). Errors that name the staged path name `destination` instead.
  void write_to(const std::filesystem::path& destination,
                const std::function<void(const std::filesystem::path&)>& writer);
  /// A new empty folder that replaces the folder `destination` on commit; missing parent folders
  /// are made. The caller checks that `destination` may be replaced (check_replaceable_folder).
  [[nodiscard]] std::filesystem::path stage_folder(const std::filesystem::path& destination);

  /// Moves every staged output into place. When one cannot be, those already moved are put back
  /// and FileError is thrown.
  void commit();

 private:
  detail::StagedOutput& stage(const std::filesystem::path& destination, bool folder);
  std::vector<detail::StagedOutput> entries_;
};

}  // namespace sightline
