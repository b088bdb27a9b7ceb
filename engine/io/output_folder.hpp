#pragma once
/// @file Output folders that skelarm owns: a run or batch folder is written into a hidden
/// staging folder beside its destination and committed by one atomic exchange, and only a folder
/// that skelarm itself wrote (it carries a marker file) is ever replaced. Anything else at the
/// destination — a plain file, someone's project, the current directory — is refused untouched.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace skelarm::io {

/// An output path skelarm refuses to write (exit 2): what is there was not written by skelarm,
/// or the path itself is unusable. what() names the path and the reason.
class OutputRefused : public std::runtime_error {
 public:
  OutputRefused(const std::filesystem::path& path, const std::string& reason);
  /// The refused path as normalised.
  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
};

/// What a skelarm folder holds; each kind has its own marker file.
enum class FolderKind { run, batch };

/// How a staged folder lands: replacing the destination whole, or merged into it entry by entry.
enum class CommitMode { replace, merge };

/// The marker file a folder of `kind` carries (".skelarm-run", ".skelarm-batch").
std::string_view marker_name(FolderKind kind);

/// An output path from the command line made absolute and lexically normal, without a trailing
/// separator. Throws OutputRefused for an empty path, the file-system root, and (unless
/// `allow_current`) the current directory or any folder above it: replacing those would remove
/// the caller's own work.
std::filesystem::path normalise_output_path(const std::filesystem::path& given,
                                            bool allow_current = false);

/// Whether `folder` is one that skelarm wrote as `kind`: it carries the marker, or (folders of
/// earlier versions, written before markers existed) holds only names skelarm writes there.
bool is_skelarm_folder(const std::filesystem::path& folder, FolderKind kind);

/// Throws OutputRefused unless `destination` is absent, an empty folder, or a folder skelarm
/// wrote as `kind`.
void check_replaceable(const std::filesystem::path& destination, FolderKind kind);

/// Make `folder` a skelarm folder of `kind` written in place (a batch folder, whose runs are
/// committed one by one): refused as check_replaceable refuses, else created with its parents
/// and marked. Returns the normalised path.
std::filesystem::path claim_folder(const std::filesystem::path& folder, FolderKind kind);

/// A name derived from input (a scenario's or a log's file name, a batch run name) made safe as
/// one path component: separators, control characters and anything outside [A-Za-z0-9._+-]
/// become '_', leading dots are dropped, and an empty or all-dot result becomes `fallback`.
std::string safe_component(std::string_view name, std::string_view fallback);

/// A destination folder being written: a hidden staging folder beside it that either replaces
/// the destination whole (commit) or is removed with every parent folder it had to create.
class StagedFolder {
 public:
  /// Checks the destination (check_replaceable), removes stale staging folders of runs that no
  /// longer exist, creates the missing parents and the staging folder with its marker.
  /// Throws OutputRefused, or std::filesystem::filesystem_error when a folder cannot be made.
  /// With CommitMode::merge the destination may be the current directory (re-rendering the run
  /// folder one stands in); commit_into must then be used.
  StagedFolder(std::filesystem::path destination, FolderKind kind,
               CommitMode mode = CommitMode::replace);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  /// Where to write the folder's contents.
  const std::filesystem::path& path() const noexcept { return staging_; }
  /// The normalised destination.
  const std::filesystem::path& destination() const noexcept { return destination_; }

  /// Replace the destination by the staged folder in one atomic exchange, under an exclusive
  /// lock of the parent folder shared by every skelarm process; the previous folder is removed
  /// afterwards. Throws OutputRefused when something not written by skelarm appeared at the
  /// destination meanwhile, std::runtime_error when the lock is not had within `lock_timeout_s`.
  void commit(double lock_timeout_s = 30.0);

  /// Move every staged entry into the destination (created when absent), replacing entries of
  /// the same name and keeping the others: re-rendering or re-reporting a saved run in place.
  void commit_into(double lock_timeout_s = 30.0);

 private:
  void remove_staging() noexcept;

  std::filesystem::path destination_;
  std::filesystem::path staging_;
  FolderKind kind_;
  std::vector<std::filesystem::path> created_parents_;  ///< outermost last
  bool committed_{false};
};

/// Remove the staging folders beside `destination` whose process is gone (a killed run's); only
/// folders named as StagedFolder names them and carrying a marker are touched. Returns how many.
int remove_stale_staging(const std::filesystem::path& destination);

}  // namespace skelarm::io
