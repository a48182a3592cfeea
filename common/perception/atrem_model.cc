#include "common/perception/atrem_model.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/util/parse_int.h"

namespace dtd3::perception {
namespace {

namespace fs = std::filesystem;
constexpr const char* kFormat = "dtd3-atrem-v1";
constexpr const char* kManifest = "atrem_manifest.txt";
constexpr const char* kWeights = "atrem.bin";

using util::Status;
using util::StatusOr;

}  // namespace

Status SaveAtremModel(const std::string& dir, const AtremPredictor& predictor, const std::string& note) {
  const std::string tmp = dir + ".tmp";
  auto fail = [](const std::string& what) { return Status::Internal("ATREM model: " + what); };
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (ec) return fail("cannot create " + tmp + ": " + ec.message());
  const std::vector<float> flat = predictor.FlatParameters();
  {
    std::ofstream out(tmp + "/" + kWeights, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(flat.data()), static_cast<std::streamsize>(flat.size() * sizeof(float)));
    out.close();
    if (!out) return fail("cannot write " + tmp + "/" + kWeights);
  }
  {
    std::ofstream out(tmp + "/" + kManifest, std::ios::trunc);
    std::string one_line_note = note;
    for (char& c : one_line_note) {
      if (c == '\n') c = ' ';
    }
    out << "format " << kFormat << "\nlayout_hash " << predictor.LayoutHash() << "\nfloats " << flat.size()
        << "\nshape " << predictor.shape().DebugString() << "\nnote " << one_line_note << "\n";
    out.close();
    if (!out) return fail("cannot write " + tmp + "/" + kManifest);
  }
  fs::remove_all(dir, ec);
  fs::rename(tmp, dir, ec);
  if (ec) return fail("cannot rename " + tmp + " to " + dir + ": " + ec.message());
  return Status::Ok();
}

StatusOr<AtremModelInfo> ReadAtremModelInfo(const std::string& dir) {
  const std::string path = dir + "/" + kManifest;
  std::ifstream in(path);
  if (!in) {
    return Status::NotFound("ATREM model: cannot read " + path + " (write one with `dtd3 pretrain-atrem --out " + dir +
                            "`)");
  }
  auto bad = [&path](const std::string& what) { return Status::DataLoss("ATREM model: " + path + ": " + what); };
  AtremModelInfo info;
  std::string line, format;
  bool have_hash = false, have_floats = false;
  while (std::getline(in, line)) {
    const size_t space = line.find(' ');
    const std::string key = line.substr(0, space), value = space == std::string::npos ? "" : line.substr(space + 1);
    if (key == "format") format = value;
    if (key == "layout_hash" && !(have_hash = util::ParseWholeInt(value, &info.layout_hash))) {
      return bad("malformed layout_hash (" + value + ")");
    }
    if (key == "floats" && !(have_floats = util::ParseWholeInt(value, &info.floats)))
      return bad("malformed floats (" + value + ")");
    if (key == "shape") info.shape = value;
    if (key == "note") info.note = value;
  }
  if (format != kFormat) return bad("format (" + format + ") is not " + kFormat);
  if (!have_hash || !have_floats) return bad("layout_hash and floats are required");
  return info;
}

Status LoadAtremModel(const std::string& dir, AtremPredictor* predictor) {
  const StatusOr<AtremModelInfo> read = ReadAtremModelInfo(dir);
  if (!read.ok()) return read.status();
  const AtremModelInfo& info = *read;
  if (info.layout_hash != predictor->LayoutHash() || info.floats != predictor->num_parameters()) {
    return Status::FailedPrecondition("ATREM model: " + dir + " holds a network of shape {" + info.shape +
                                      "} (layout " + std::to_string(info.layout_hash) +
                                      "), the configuration asks for {" + predictor->shape().DebugString() +
                                      "} (layout " + std::to_string(predictor->LayoutHash()) + ")");
  }
  const std::string path = dir + "/" + kWeights;
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return Status::NotFound("ATREM model: cannot read " + path);
  const auto bytes = static_cast<uint64_t>(in.tellg());
  if (bytes != info.floats * sizeof(float)) {
    return Status::DataLoss("ATREM model: " + path + " holds " + std::to_string(bytes) + " bytes, expected " +
                            std::to_string(info.floats * sizeof(float)));
  }
  std::vector<float> flat(info.floats);
  in.seekg(0);
  in.read(reinterpret_cast<char*>(flat.data()), static_cast<std::streamsize>(bytes));
  if (!in) return Status::DataLoss("ATREM model: short read of " + path);
  predictor->LoadFlatParameters(flat);
  return Status::Ok();
}

}  // namespace dtd3::perception
