#include "coarse/io/trajectory_reader.hpp"

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <map>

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
  {
    FILE* raw = std::fopen(first.c_str(), "rb");
    if (!raw) throw ParseError(fmt::format("{}: cannot open", first));
    unsigned char sig[8] = {0};
    const std::size_t got = std::fread(sig, 1, 8, raw);
    std::fclose(raw);
    static const unsigned char hdf5[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    if (got == 8 && std::equal(sig, sig + 8, hdf5)) return DumpFormat::h5md;
  }
  TextSource src(first);
  std::string_view line;
  std::vector<std::string_view> tok;
  if (!src.next(line)) throw ParseError(fmt::format("{}: empty file", first));
  if (line.rfind("ITEM: ", 0) == 0) return DumpFormat::lammps;
  split_tokens(line, tok);
  if (!tok.empty() && tok[0] == "#") return DumpFormat::mercurydpm;  // an .fstat: its .data is read
  if (tok[0] == "MercuryDPM") return DumpFormat::mercurydpm;         // a .restart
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

std::vector<Snapshot> read_lammps(const std::string& path, const ReadOptions& options, DumpFormat format) {
  std::vector<Snapshot> out;
  for (const std::string& file : expand_pattern(path)) {
    LammpsDumpReader reader(file);
    LammpsFrame f;
    while (reader.next(f)) {
      if (f.label != "ATOMS")
        throw ParseError(fmt::format("{}:{}: `ITEM: NUMBER OF {}`: this is a dump local (contacts); give it as the "
                                     "contact file (--contacts) of an atom dump", file, f.first_line, f.label));
      out.push_back(snapshot_from_atoms(f, options));
    }
  }
  if (out.empty()) throw ParseError(fmt::format("{}: no frame", path));
  if (options.contacts.empty()) return out;

  std::map<std::int64_t, std::size_t> by_step;
  for (std::size_t k = 0; k < out.size(); ++k)
    if (!by_step.emplace(out[k].step, k).second)
      throw ParseError(fmt::format("{}: step {} appears twice in the atom dump: contacts cannot be matched", out[k].source, out[k].step));
  std::string spec = options.contact_columns;
  if (spec.empty() && format == DumpFormat::liggghts) spec = "liggghts";
  std::size_t matched = 0;
  for (const std::string& file : expand_pattern(options.contacts)) {
    LammpsDumpReader reader(file);
    LammpsFrame f;
    while (reader.next(f)) {
      const auto it = by_step.find(f.step);
      if (it == by_step.end()) continue;  // contacts of a step without atoms
      Snapshot& s = out[it->second];
      s.contacts = contacts_from_local(f, resolve_contact_columns(spec, f), s, options);
      ++matched;
    }
  }
  if (matched == 0)
    throw ParseError(fmt::format("{}: no contact frame has the step of an atom frame of {}", options.contacts, path));
  return out;
}

}  // namespace

std::vector<Snapshot> read_trajectory(const std::string& path, const ReadOptions& options) {
  DumpFormat format = options.format == DumpFormat::automatic ? detect_format(path) : options.format;
  switch (format) {
    case DumpFormat::lammps:
    case DumpFormat::liggghts:
      return read_lammps(path, options, format);
    case DumpFormat::mercurydpm: {
      fs::path p(path);
      std::string data = path;
      const std::string ext = p.extension() == ".gz" ? p.stem().extension().string() : p.extension().string();
      if (ext == ".fstat" || ext == ".restart") {  // given the companion: read the .data beside it
        fs::path d = p;
        if (d.extension() == ".gz") d.replace_extension();
        d.replace_extension(".data");
        data = fs::exists(d) ? d.string() : d.string() + ".gz";
      }
      return read_mercury(data, options);
    }
    case DumpFormat::h5md: {
      const H5mdReader reader(path);
      std::vector<Snapshot> out;
      out.reserve(reader.frame_count());
      for (std::size_t k = 0; k < reader.frame_count(); ++k) out.push_back(reader.read_frame(k));
      return out;
    }
    case DumpFormat::automatic:
      break;
  }
  throw ParseError(fmt::format("{}: no reader for format {}", path, to_string(format)));
}

}  // namespace mm::coarse::io
