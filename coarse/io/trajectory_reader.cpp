#include "coarse/io/trajectory_reader.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <fmt/format.h>
#include <memory>
#include <optional>

#include "coarse/io/h5md_reader.hpp"
#include "coarse/io/lammps_atoms.hpp"
#include "coarse/io/lammps_dump.hpp"
#include "coarse/io/lammps_local.hpp"
#include "coarse/io/mercury.hpp"
#include "coarse/io/text_source.hpp"

namespace mm::coarse::io {

namespace fs = std::filesystem;

DumpFormat parse_dump_format(const std::string& name) {
  if (name == "auto") return DumpFormat::automatic;
  if (name == "lammps") return DumpFormat::lammps;
  if (name == "liggghts") return DumpFormat::liggghts;
  if (name == "mercurydpm") return DumpFormat::mercurydpm;
  if (name == "h5md") return DumpFormat::h5md;
  throw std::invalid_argument(fmt::format("--format `{}`: expected auto, lammps, liggghts, mercurydpm or h5md", name));
}

const char* to_string(DumpFormat f) {
  switch (f) {
    case DumpFormat::automatic: return "auto";
    case DumpFormat::lammps: return "lammps";
    case DumpFormat::liggghts: return "liggghts";
    case DumpFormat::mercurydpm: return "mercurydpm";
    case DumpFormat::h5md: return "h5md";
  }
  return "?";
}

std::vector<std::string> expand_pattern(const std::string& pattern) {
  const auto star = pattern.find('*');
  if (star == std::string::npos) return {pattern};
  if (pattern.find('*', star + 1) != std::string::npos)
    throw ParseError(fmt::format("{}: only one `*` is allowed in a file pattern", pattern));
  const fs::path p(pattern);
  const std::string name = p.filename().string();
  if (p.parent_path().string().find('*') != std::string::npos)
    throw ParseError(fmt::format("{}: `*` must be in the file name, not the folder", pattern));
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const auto s = name.find('*');
  const std::string head = name.substr(0, s), tail = name.substr(s + 1);
  std::vector<std::pair<long long, std::string>> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string f = e.path().filename().string();
    if (f.size() <= head.size() + tail.size() || f.compare(0, head.size(), head) != 0 ||
        f.compare(f.size() - tail.size(), tail.size(), tail) != 0)
      continue;
    const std::string mid = f.substr(head.size(), f.size() - head.size() - tail.size());
    if (mid.find_first_not_of("0123456789") != std::string::npos || mid.size() > 18) continue;
    found.emplace_back(std::stoll(mid), e.path().string());
  }
  if (ec) throw ParseError(fmt::format("{}: cannot list folder {} ({})", pattern, dir.string(), ec.message()));
  if (found.empty()) throw ParseError(fmt::format("{}: no file matches (the `*` stands for a step number)", pattern));
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto& f : found) out.push_back(f.second);
  return out;
}

DumpFormat detect_format(const std::string& path) {
  const std::string first = expand_pattern(path).front();
  if (!std::ifstream(first, std::ios::binary)) throw ParseError(fmt::format("{}: cannot open", first));
  if (has_hdf5_signature(first)) return DumpFormat::h5md;
  TextSource src(first);
  std::string_view line;
  std::vector<std::string_view> tok;
  if (!src.next(line)) throw ParseError(fmt::format("{}: empty file", first));
  if (line.rfind("ITEM: ", 0) == 0) return DumpFormat::lammps;
  split_tokens(line, tok);
  if (tok.empty()) throw ParseError(fmt::format("{}:1: blank first line: unknown dump format; give --format", first));
  if (tok[0] == "#") return DumpFormat::mercurydpm;           // an .fstat: its .data is read
  if (tok[0] == "MercuryDPM") return DumpFormat::mercurydpm;  // a .restart
  if (tok.size() == 8) {
    std::string_view second;
    std::vector<std::string_view> tok2;
    if (src.next(second)) split_tokens(second, tok2);
    if (tok2.size() == 14 || tok2.empty()) return DumpFormat::mercurydpm;
  }
  throw ParseError(fmt::format("{}:1: unknown dump format (not LAMMPS/LIGGGHTS `ITEM:` text, not MercuryDPM .data, "
                               "not HDF5); give --format", first));
}

namespace {

// LAMMPS/LIGGGHTS atom frames (one file, or a pattern's files in step order), with the contact
// frame of the same step from the contact file(s), both read forwards once.
class LammpsSource final : public SnapshotSource {
 public:
  LammpsSource(const std::string& path, const ReadOptions& options, DumpFormat format)
      : path_(path), options_(options), files_(expand_pattern(path)) {
    spec_ = options.contact_columns;
    if (spec_.empty() && format == DumpFormat::liggghts) spec_ = "liggghts";
    if (!options.contacts.empty()) contact_files_ = expand_pattern(options.contacts);
  }

  bool next(Snapshot& s) override {
    LammpsFrame f;
    for (;;) {
      if (!reader_) {
        if (file_ == files_.size()) return finish();
        reader_ = std::make_unique<LammpsDumpReader>(files_[file_++]);
      }
      if (reader_->next(f)) break;
      reader_.reset();
    }
    if (f.label != "ATOMS")
      throw ParseError(fmt::format("{}:{}: `ITEM: NUMBER OF {}`: this is a dump local (contacts); give it as the "
                                   "contact file (--contacts) of an atom dump", f.path, f.first_line, f.label));
    if (frames_ > 0 && f.step <= last_step_)
      throw ParseError(fmt::format("{}:{}: step {} after step {}: atom frames must come in increasing step order",
                                   f.path, f.first_line, f.step, last_step_));
    last_step_ = f.step;
    ++frames_;
    s = snapshot_from_atoms(f, options_);
    if (!contact_files_.empty()) attach_contacts(s);
    return true;
  }

 private:
  bool next_contact_frame() {
    for (;;) {
      if (!contact_reader_) {
        if (contact_file_ == contact_files_.size()) return false;
        contact_reader_ = std::make_unique<LammpsDumpReader>(contact_files_[contact_file_++]);
      }
      LammpsFrame c;
      if (contact_reader_->next(c)) {
        if (pending_seen_ && c.step < pending_step_)
          throw ParseError(fmt::format("{}:{}: contact step {} after step {}: contact frames must come in increasing step order",
                                       c.path, c.first_line, c.step, pending_step_));
        pending_seen_ = true;
        pending_step_ = c.step;
        pending_ = std::move(c);
        return true;
      }
      contact_reader_.reset();
    }
  }

  void attach_contacts(Snapshot& s) {
    for (;;) {
      if (!pending_ && !next_contact_frame()) {
        // The contact dump ended before the atom dump: cut short (a run killed or a copy
        // truncated), its missing frames would read as frames without contacts.
        if (pending_seen_)
          throw ParseError(fmt::format("{}: ends at step {}, before the atom frame of step {} ({}): a truncated "
                                       "contact dump? (cut the atom dump to the same steps)",
                                       options_.contacts, pending_step_, s.step, s.source));
        return;
      }
      if (pending_->step == s.step) {
        s.contacts = contacts_from_local(*pending_, resolve_contact_columns(spec_, *pending_), s, options_);
        pending_.reset();
        ++matched_;
        return;
      }
      if (pending_->step > s.step) return;  // a later atom frame's contacts
      pending_.reset();                     // contacts of a step without atoms
    }
  }

  bool finish() {
    if (frames_ == 0) throw ParseError(fmt::format("{}: no frame", path_));
    if (!contact_files_.empty() && matched_ == 0)
      throw ParseError(fmt::format("{}: no contact frame has the step of an atom frame of {}", options_.contacts, path_));
    return false;
  }

  std::string path_;
  ReadOptions options_;
  std::vector<std::string> files_, contact_files_;
  std::string spec_;
  std::size_t file_ = 0, contact_file_ = 0, frames_ = 0, matched_ = 0;
  std::int64_t last_step_ = 0, pending_step_ = 0;
  bool pending_seen_ = false;
  std::unique_ptr<LammpsDumpReader> reader_, contact_reader_;
  std::optional<LammpsFrame> pending_;
};

class MercuryTrajectory final : public SnapshotSource {
 public:
  MercuryTrajectory(const std::string& data, const ReadOptions& o) : source_(data, o) {}
  bool next(Snapshot& s) override { return source_.next(s); }

 private:
  MercurySource source_;
};

class H5mdTrajectory final : public SnapshotSource {
 public:
  explicit H5mdTrajectory(const std::string& path) : reader_(path) {}
  bool next(Snapshot& s) override {
    if (frame_ == reader_.frame_count()) return false;
    s = reader_.read_frame(frame_++);
    return true;
  }

 private:
  H5mdReader reader_;
  std::size_t frame_ = 0;
};

// The .data beside a MercuryDPM .fstat or .restart given as input.
std::string mercury_data_path(const std::string& path) {
  const fs::path p(path);
  const std::string ext = p.extension() == ".gz" ? p.stem().extension().string() : p.extension().string();
  if (ext != ".fstat" && ext != ".restart") return path;
  fs::path d = p;
  if (d.extension() == ".gz") d.replace_extension();
  d.replace_extension(".data");
  return fs::exists(d) ? d.string() : d.string() + ".gz";
}

}  // namespace

std::unique_ptr<SnapshotSource> open_trajectory(const std::string& path, const ReadOptions& options) {
  const DumpFormat format = options.format == DumpFormat::automatic ? detect_format(path) : options.format;
  switch (format) {
    case DumpFormat::lammps:
    case DumpFormat::liggghts:
      return std::make_unique<LammpsSource>(path, options, format);
    case DumpFormat::mercurydpm:
      return std::make_unique<MercuryTrajectory>(mercury_data_path(path), options);
    case DumpFormat::h5md:
      return std::make_unique<H5mdTrajectory>(path);
    case DumpFormat::automatic:
      break;
  }
  throw ParseError(fmt::format("{}: no reader for format {}", path, to_string(format)));
}

std::vector<Snapshot> read_trajectory(const std::string& path, const ReadOptions& options) {
  const auto source = open_trajectory(path, options);
  std::vector<Snapshot> out;
  Snapshot s;
  while (source->next(s)) out.push_back(std::move(s));
  return out;
}

}  // namespace mm::coarse::io
