// Files we write are plain H5MD for third-party tools: h5py reads every field with the layout and
// values docs/trajectory-format.md promises. Skipped when no python3 with h5py is installed.
#include "coarse/io/h5md_writer.hpp"
#include "h5md_test_util.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

namespace mm::coarse {
namespace {

std::string python_with_h5py() {
  for (const char* py : {"python3", "/usr/bin/python3"}) {
    const std::string cmd = std::string(py) + " -c 'import h5py' >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return py;
  }
  return "";
}

// Positions with a known formula, so the script can check values without a second copy.
Snapshot known_frame(int f, std::size_t n) {
  Snapshot s;
  s.step = 100 * f;
  s.time = 0.5 * f;
  s.box.lo = Vec3(-1, -2, -3);
  s.box.hi = Vec3(1, 2, 3 + f);
  s.box.periodic = {true, true, false};
  for (std::size_t i = 0; i < n; ++i) {
    s.particles.id.push_back(std::int64_t(10 + i));
    s.particles.position.emplace_back(0.5 * double(i), double(f), -double(i));
    s.particles.velocity.emplace_back(1, 2, 3);
    s.particles.radius.push_back(0.25 + 0.125 * double(i));
    s.particles.mass.push_back(1.0);
  }
  Contacts c;
  for (int k = 0; k < f; ++k) {  // frame f has f contacts
    c.id_i.push_back(10);
    c.id_j.push_back(11 + k);
    c.force.emplace_back(f, k, 0);
    c.overlap.push_back(1e-3 * k);
  }
  s.contacts = c;
  return s;
}

const char* kScript = R"PY(
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
assert list(f["h5md"].attrs["version"]) == [1, 1]
assert f["h5md/creator"].attrs["name"].decode() == "micromacro"
assert f["h5md/author"].attrs["name"].decode() == "tester"
box = f["particles/all/box"]
assert int(box.attrs["dimension"]) == 3
assert [b.decode() for b in box.attrs["boundary"]] == ["periodic", "periodic", "none"]
pos = f["particles/all/position/value"]
assert pos.shape == (4, 6, 3), pos.shape
assert pos.maxshape[0] is None and pos.chunks is not None
for fr in range(4):
    for i in range(6):
        assert list(pos[fr, i]) == [0.5 * i, fr, -i]
    assert list(box["edges/value"][fr]) == [2, 4, 6 + fr]
    assert list(box["offset/value"][fr]) == [-1, -2, -3]
assert list(f["particles/all/position/step"][:]) == [0, 100, 200, 300]
assert list(f["particles/all/position/time"][:]) == [0, 0.5, 1, 1.5]
assert list(f["particles/all/id"][:]) == list(range(10, 16))
assert np.all(f["particles/all/radius"][:] == 0.25 + 0.125 * np.arange(6))
assert f["particles/all/velocity/value"].shape == (4, 6, 3)
c = f["contacts/all"]
assert list(c["count"][:]) == [0, 1, 2, 3]
assert list(c["offset"][:]) == [0, 0, 1, 3]
assert c["force"].shape == (6, 3) and c["id_i"].shape == (6,)
o, n = c["offset"][3], c["count"][3]
assert list(c["id_j"][o:o + n]) == [11, 12, 13]
assert list(c["force"][o + 2]) == [3, 2, 0]
assert c["overlap"][o + 2] == 2e-3
assert "branch" not in c
e = f["observables/energy"]
assert list(e["step"][:]) == [0, 100, 200, 300] and list(e["value"][:]) == [0, 1, 4, 9]
print("h5py ok")
)PY";

TEST(H5mdH5py, ThirdPartyReaderSeesTheDocumentedLayout) {
  const std::string py = python_with_h5py();
  if (py.empty()) GTEST_SKIP() << "no python3 with h5py (apt-get install python3-h5py)";
  test::ScratchDir dir;
  const std::string file = dir.file("for_h5py.h5");
  {
    H5mdWriterOptions opt;
    opt.author = "tester";
    H5mdWriter w(file, opt);
    for (int f = 0; f < 4; ++f) {
      w.append(known_frame(f, 6));
      w.append_observables(100 * f, 0.5 * f, {{"energy", double(f * f)}});
    }
  }
  const std::string script = dir.file("check.py");
  std::ofstream(script) << kScript;
  const std::string out = dir.file("out.txt");
  const int rc = std::system((py + " " + script + " " + file + " > " + out + " 2>&1").c_str());
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("h5py ok"), std::string::npos) << text;
}

}  // namespace
}  // namespace mm::coarse
