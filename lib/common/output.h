// SPDX-License-Identifier: GPL-3.0-or-later
// Output files that appear whole or not at all.
//
// A command stages each output it will write, writes to the staged (temporary) path, and
// commits once everything succeeded: the files are then renamed onto their final names.
// If the command throws before commit, the transaction's destructor removes every staged
// file, so a failed command leaves no output behind, complete or partial. SIGINT, SIGTERM,
// SIGHUP and the other signals that end a process by default (SIGQUIT, SIGALRM, SIGUSR1/2,
// SIGXCPU, SIGXFSZ, SIGVTALRM, SIGPROF, where nothing else handles them) remove the staged
// files of live transactions before the process dies; what a SIGKILL leaves (hidden,
// .NAME.partial-PID-N.EXT) is removed when an output of that name is next staged and process
// PID no longer exists.
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace workspan {

class OutputTransaction {
 public:
  OutputTransaction() = default;
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;
  ~OutputTransaction();

  /// Reserve `final_path` and return a temporary path beside it with the extension of
  /// `final_path` as given (writers that choose a format by extension keep working, also
  /// through a symlink whose target has another extension or none). Throws InputError when the
  /// folder does not exist, `final_path` is a folder, a device, FIFO or socket, or names the
  /// same file as an output staged before (compared by identity: "./x" and "x", or a
  /// symlink, are one file). A symlink at `final_path` stays; its target is replaced.
  std::filesystem::path stage(const std::filesystem::path& final_path);

  /// Whether `path` names (by identity, as stage() compares) a file staged before.
  bool stages(const std::filesystem::path& path) const;

  /// Flush every staged file to the disk (fsync), then rename each onto its final path.
  /// Throws InputError when a staged file was never written, cannot be flushed (a full
  /// disk) or a rename fails; then nothing more is renamed.
  void commit();

 private:
  struct Entry {
    std::filesystem::path temporary;
    std::filesystem::path final_path;  ///< the file renamed onto (a symlink's target)
    std::filesystem::path requested;   ///< as the caller named it, for messages
    int slot = -1;                     ///< its place in the signal handler's list
  };
  std::vector<Entry> entries_;
  bool committed_ = false;
};

/// A folder the command created for its outputs (the missing levels of `--export DIR`): when
/// the command fails, or a signal stops it (as above), it is removed again if it is
/// empty (after the staged files), deepest first. Up to 64 folders.
void note_created_folder(const std::filesystem::path& folder);

/// Remove the noted folders that are empty, deepest first (a failed command's last step).
void remove_created_folders();

/// Create `dir` and its missing parents, outermost first, each one made noted as above and
/// appended to `created`. Returns "" when `dir` is a folder afterwards, else why not and what
/// to do (the folder that could not be made, the reason and the fix: a dangling symbolic link
/// or a loop of them is named as one); the levels made before stay in `created`.
std::string create_folders(const std::filesystem::path& dir,
                           std::vector<std::filesystem::path>& created);

/// Write one file atomically: `writer` writes to a temporary path, which is renamed onto
/// `path` when `writer` returns; when it throws, the temporary file is removed.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& temporary)>& writer);

/// Write `text` to `path` (typically a staged output) as it is, or throw InputError naming
/// the file when it cannot be written (a full disk, a vanished folder).
void write_text_file(const std::filesystem::path& path, const std::string& text);

/// A file written through a text buffer, about 1 MiB at a time, every write checked: the
/// constructor throws InputError naming the file when it cannot be opened, finish() when the
/// writes failed (a full disk). Append to `text`, call row_done() after each row.
class ChunkedWriter {
 public:
  explicit ChunkedWriter(const std::filesystem::path& path);
  std::string text;
  void row_done() {
    if (text.size() > kChunk) flush();
  }
  void finish();

 private:
  static constexpr std::size_t kChunk = std::size_t(1) << 20;
  void flush();
  std::filesystem::path path_;
  std::ofstream out_;
};

}  // namespace workspan
