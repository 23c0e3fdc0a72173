#include "sightline/geometry/atomic_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <csignal>  // kill
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <system_error>

#include "sightline/geometry/error.hpp"

namespace sightline {
namespace fs = std::filesystem;
namespace {

// Names of what a run stages: ".NAME.sightline-tmp.PID.N" (a new file or folder),
// ".NAME.sightline-old.PID.N" (what it replaces, until the commit is done) and
// ".sightline-journal.PID.N" (the list of a commit in progress).
constexpr std::string_view kStaged = ".sightline-tmp.";
constexpr std::string_view kOld = ".sightline-old.";
constexpr std::string_view kJournal = ".sightline-journal.";

std::atomic<unsigned> g_counter{0};

// This machine's name as it goes into staged names: a folder on a shared file system (NFS, a
// cluster's home) holds files staged on other machines, whose processes cannot be seen here.
const std::string& host() {
  static const std::string name = [] {
    std::array<char, 256> buffer{};
    if (::gethostname(buffer.data(), buffer.size() - 1) != 0) return std::string();
    std::string h(buffer.data());
    for (char& c : h) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-') c = '_';
    }
    return h.substr(0, 64);
  }();
  return name;
}

// "PID.N@HOST": this process, a counter, this machine.
std::string unique_suffix() {
  return std::to_string(::getpid()) + "." + std::to_string(g_counter++) +
         (host().empty() ? "" : "@" + host());
}

fs::path folder_of(const fs::path& p) {
  return p.parent_path().empty() ? fs::path(".") : p.parent_path();
}

// A hidden sibling of `destination` with `tag` and this process's id (names stay below the
// usual 255-byte limit).
fs::path sibling(const fs::path& destination, std::string_view tag, const std::string& suffix) {
  const std::string name = destination.filename().string().substr(0, 200);
  return folder_of(destination) / ("." + name + std::string(tag) + suffix);
}

// Who staged a file, from its name ("...TAG.PID.N@HOST"; no "@HOST" counts as this machine).
struct Owner {
  pid_t pid = 0;      // 0: not a name of ours
  bool here = false;  // staged on this machine, so whether it runs can be told
};
Owner owner_of(const std::string& name) {
  for (const std::string_view tag : {kStaged, kOld, kJournal}) {
    const auto at = name.rfind(tag);
    if (at == std::string::npos) continue;
    const std::string rest = name.substr(at + tag.size());
    const auto dot = rest.find('.');
    if (dot == std::string::npos || dot == 0 || dot > 9) return {};
    if (!std::all_of(rest.begin(), rest.begin() + static_cast<long>(dot),
                     [](char c) { return c >= '0' && c <= '9'; }))
      return {};
    const auto at_host = rest.find('@');
    const bool here = at_host == std::string::npos || rest.substr(at_host + 1) == host();
    return {static_cast<pid_t>(std::stol(rest.substr(0, dot))), here};
  }
  return {};
}

bool alive(pid_t pid) { return pid == ::getpid() || ::kill(pid, 0) == 0 || errno == EPERM; }

// The file a destination stands for: a link is followed (its target is what gets replaced).
fs::path resolved(const fs::path& p) {
  std::error_code ec;
  if (fs::is_symlink(p, ec)) {
    const fs::path target = fs::canonical(p, ec);
    if (ec) throw InputError(p.string() + ": a link to nothing; refusing to write through it");
    return target;
  }
  return p;
}

// Absolute, with links and "." / ".." resolved as far as the path exists, no trailing separator.
fs::path normal(const fs::path& p) {
  std::error_code ec;
  fs::path n = fs::weakly_canonical(fs::absolute(p, ec), ec);
  if (ec) n = fs::absolute(p).lexically_normal();
  return n.has_filename() || !n.has_relative_path() ? n : n.parent_path();
}

bool inside(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

using detail::StagedOutput;

// Journal: one line per entry, "F|D <n>:<staged> <n>:<destination> <n>:<backup>".
std::string journal_text(const std::vector<StagedOutput>& entries) {
  std::ostringstream out;
  out << "sightline-journal 1\n";
  for (const auto& e : entries) {
    out << (e.folder ? 'D' : 'F');
    for (const auto* p : {&e.staged, &e.destination, &e.backup}) {
      const std::string text = p->empty() ? std::string() : fs::absolute(*p).string();
      out << ' ' << text.size() << ':' << text;
    }
    out << '\n';
  }
  return out.str();
}

// The entries of a journal, or none when it cannot be read (then it is left for a person).
bool read_journal(const fs::path& file, std::vector<StagedOutput>& entries) {
  std::ifstream in(file, std::ios::binary);
  std::string header;
  if (!std::getline(in, header) || header != "sightline-journal 1") return false;
  char kind = 0;
  while (in >> kind) {
    if (kind != 'D' && kind != 'F') return false;
    StagedOutput e;
    e.folder = kind == 'D';
    for (auto* p : {&e.staged, &e.destination, &e.backup}) {
      std::size_t size = 0;
      char colon = 0;
      if (!(in >> size) || !in.get(colon) || colon != ':' || size > 65536) return false;
      std::string text(size, '\0');
      if (!in.read(text.data(), static_cast<std::streamsize>(size))) return false;
      *p = text;
    }
    entries.push_back(std::move(e));
  }
  return in.eof();
}

// Moves one entry into place (or back out of it). Returns false with `ec` set on failure.
void move_into_place(const StagedOutput& e, std::error_code& ec) {
  if (e.folder) {
    if (fs::exists(fs::symlink_status(e.destination))) fs::rename(e.destination, e.backup, ec);
    if (!ec) fs::rename(e.staged, e.destination, ec);
  } else {
    fs::rename(e.staged, e.destination, ec);
  }
}

void remove_journal_and_backups(const std::vector<StagedOutput>& entries,
                                const std::vector<fs::path>& journals) {
  std::error_code ignored;
  for (const auto& e : entries) {
    if (!e.backup.empty()) fs::remove_all(e.backup, ignored);
  }
  for (const auto& j : journals) fs::remove(j, ignored);
}

std::string no_folder(const fs::path& output) {
  return output.string() + ": cannot open for writing (no folder '" + folder_of(output).string() +
         "')";
}

}  // namespace

void check_file_output(const fs::path& output) {
  if (output.empty()) return;
  std::error_code ec;
  const fs::path target = resolved(output);
  const auto status = fs::status(target, ec);
  if (!fs::exists(status)) {
    if (!fs::is_directory(folder_of(target), ec)) throw FileError(no_folder(output));
    return;
  }
  if (fs::is_directory(status))
    throw InputError(output.string() + ": is a folder; give a file name");
  if (!fs::is_regular_file(status)) {
    throw InputError(output.string() +
                     ": not a regular file (a device, FIFO or socket); refusing to write to it");
  }
}

void check_outputs_distinct(const std::vector<fs::path>& inputs,
                            const std::vector<fs::path>& outputs) {
  for (std::size_t a = 0; a < outputs.size(); ++a) {
    if (outputs[a].empty()) continue;
    const fs::path out = normal(outputs[a]);
    const auto refuse = [&](const fs::path& other, const std::string& relation) {
      throw InputError(outputs[a].string() + ": " + relation + " '" + other.string() +
                       "'; give another output path (sightline never writes over its inputs)");
    };
    for (const auto& input : inputs) {
      if (input.empty()) continue;
      const fs::path in = normal(input);
      std::error_code ec;
      if (in == out || fs::equivalent(in, out, ec)) refuse(input, "is the input");
      if (inside(in, out)) refuse(input, "is a folder that holds the input");
      if (inside(out, in)) refuse(input, "lies inside the input folder");
    }
    for (std::size_t b = 0; b < a; ++b) {
      if (!outputs[b].empty() && normal(outputs[b]) == out)
        refuse(outputs[b], "is given twice as an output, also as");
    }
  }
}

void check_replaceable_folder(const fs::path& dir, const std::string& kind,
                              const std::function<bool(const fs::path&, bool)>& ours) {
  std::error_code ec;
  const auto status = fs::symlink_status(dir, ec);
  if (!fs::exists(status)) return;
  if (!fs::is_directory(status)) {
    throw InputError(dir.string() + ": exists and is not a folder; refusing to replace it with a " +
                     kind);
  }
  for (auto it = fs::recursive_directory_iterator(dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const fs::path relative = it->path().lexically_relative(dir);
    if (owner_of(it->path().filename().string()).pid != 0) {
      it.disable_recursion_pending();  // staged by a run of ours
      continue;
    }
    if (!ours(relative, it->is_directory(ec) && !it->is_symlink(ec))) {
      throw InputError(dir.string() + ": not a " + kind + " that sightline wrote (it holds '" +
                       relative.string() +
                       "'); refusing to replace it: give a new or empty folder");
    }
  }
  if (ec) throw FileError(dir.string() + ": cannot read the folder: " + ec.message());
}

void recover_outputs(const fs::path& dir) {
  std::error_code ec;
  std::vector<fs::path> journals, stale;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    const Owner owner = owner_of(name);
    if (owner.pid == 0 || !owner.here || alive(owner.pid)) continue;
    (name.rfind(kJournal, 0) == 0 ? journals : stale).push_back(e.path());
  }
  // Journals first: a commit that was cut short is completed from what it staged.
  for (const auto& j : journals) {
    std::vector<StagedOutput> entries;
    if (!read_journal(j, entries)) continue;
    std::vector<fs::path> copies;
    for (const auto& e : entries) {
      if (fs::exists(fs::symlink_status(e.staged))) {
        std::error_code ignored;
        move_into_place(e, ignored);
      }
      copies.push_back(folder_of(e.destination) / j.filename());
    }
    remove_journal_and_backups(entries, copies);
  }
  for (const auto& p : stale) {
    std::error_code ignored;
    fs::remove_all(p, ignored);
  }
}

OutputTransaction::~OutputTransaction() {
  for (const auto& e : entries_) {
    std::error_code ignored;
    fs::remove_all(e.staged, ignored);
  }
}

StagedOutput& OutputTransaction::stage(const fs::path& destination, bool folder) {
  if (destination.empty()) throw InputError("an output path is empty");
  if (!folder) check_file_output(destination);
  // Where it goes, as one name in a real folder: links in the folder part resolved, "." and ".."
  // gone (the staged sibling of "s/../s" would not survive the move of "s"), no trailing "/".
  const fs::path target = normal(folder ? destination : resolved(destination));
  if (!target.has_filename() || target == target.root_path()) {
    throw InputError(destination.string() + ": not a file or folder name to write to");
  }
  std::error_code ec;
  const fs::path parent = folder_of(target);
  if (folder)
    fs::create_directories(parent, ec);  // a new folder may be given a new parent (mkdir -p)
  if (!fs::is_directory(parent, ec)) throw FileError(no_folder(destination));
  recover_outputs(parent);
  const std::string suffix = unique_suffix();
  entries_.push_back(
      {sibling(target, kStaged, suffix), target, sibling(target, kOld, suffix), folder});
  return entries_.back();
}

void OutputTransaction::write_to(const fs::path& destination,
                                 const std::function<void(const fs::path&)>& writer) {
  const StagedOutput& e = stage(destination, false);
  const fs::path staged = e.staged;
  try {
    writer(staged);
  } catch (const FileError& error) {
    std::string message = error.what();
    if (const auto at = message.find(staged.string()); at != std::string::npos) {
      message.replace(at, staged.string().size(), destination.string());
    }
    throw FileError(message);
  }
}

void OutputTransaction::write(const fs::path& destination,
                              const std::function<void(std::ostream&)>& write) {
  write_to(destination, [&](const fs::path& staged) {
    std::ofstream out(staged, std::ios::binary | std::ios::trunc);
    if (!out) throw FileError(destination.string() + ": cannot open for writing");
    write(out);
    out.flush();
    if (!out) throw FileError(destination.string() + ": write failed");
  });
}

fs::path OutputTransaction::stage_folder(const fs::path& destination) {
  const StagedOutput& e = stage(destination, true);
  std::error_code ec;
  fs::create_directory(e.staged, ec);
  if (ec)
    throw FileError(destination.string() + ": cannot create a folder beside it: " + ec.message());
  return e.staged;
}

void OutputTransaction::commit() {
  if (entries_.empty()) return;
  // Everything that can be checked is checked before anything is changed.
  for (auto& e : entries_) {
    std::error_code ec;
    const auto status = fs::symlink_status(e.destination, ec);
    if (!fs::exists(status)) {
      e.backup.clear();
    } else if (e.folder != fs::is_directory(status) ||
               (!e.folder && !fs::is_regular_file(status))) {
      throw FileError(e.destination.string() +
                      (e.folder ? ": is not a folder" : ": is not a regular file") +
                      "; nothing was written");
    }
  }
  // A replaced file or folder keeps its mode; a file keeps a second name until the commit is done
  // (to put it back).
  const auto drop_file_backups = [&](std::size_t from) {
    for (std::size_t j = from; j < entries_.size(); ++j) {
      std::error_code ignored;
      if (!entries_[j].folder && !entries_[j].backup.empty())
        fs::remove(entries_[j].backup, ignored);
    }
  };
  for (auto& e : entries_) {
    if (e.backup.empty()) continue;
    std::error_code ec;
    fs::permissions(e.staged, fs::status(e.destination, ec).permissions(), ec);
    if (e.folder) continue;  // a folder is moved aside, not linked
    fs::create_hard_link(e.destination, e.backup, ec);
    if (ec) e.backup.clear();  // then a failed commit cannot put this one file back
  }
  // A journal beside every destination when the commit takes more than one rename.
  std::vector<fs::path> journals;
  if (entries_.size() > 1 || entries_.front().folder) {
    const std::string text = journal_text(entries_);
    const std::string name = std::string(kJournal) + unique_suffix();
    std::set<fs::path> folders;
    for (const auto& e : entries_) folders.insert(folder_of(e.destination));
    for (const auto& folder : folders) {
      journals.push_back(folder / name);
      std::ofstream out(journals.back(), std::ios::binary | std::ios::trunc);
      out << text;
      out.flush();
      if (!out) {
        drop_file_backups(0);
        remove_journal_and_backups({}, journals);
        throw FileError(journals.back().string() +
                        ": cannot write the commit journal; nothing was written");
      }
    }
  }
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    std::error_code ec;
    move_into_place(entries_[i], ec);
    if (!ec) continue;
    // Put back what was moved, newest first.
    for (std::size_t j = i + 1; j-- > 0;) {
      const auto& e = entries_[j];
      std::error_code ignored;
      if (j < i && e.folder) fs::rename(e.destination, e.staged, ignored);
      if (j < i && !e.folder && e.backup.empty()) fs::remove(e.destination, ignored);
      if (!e.backup.empty() && fs::exists(fs::symlink_status(e.backup)))
        fs::rename(e.backup, e.destination, ignored);
    }
    drop_file_backups(i + 1);
    remove_journal_and_backups({}, journals);
    throw FileError(entries_[i].destination.string() + ": cannot move the new " +
                    (entries_[i].folder ? "folder" : "file") + " into place (" + ec.message() +
                    "); nothing was changed");
  }
  remove_journal_and_backups(entries_, journals);
  entries_.clear();
}

void write_file_atomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  OutputTransaction outputs;
  outputs.write(path, write);
  outputs.commit();
}

}  // namespace sightline
