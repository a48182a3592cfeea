#include "common/config/policy_input.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "common/config/config.h"

namespace dtd3::config {
namespace {

namespace pb = google::protobuf;

// Sets every unset singular field of `m` (recursively) to its default, so
// the text form states each value.
void WriteOutDefaults(pb::Message* m) {
  const pb::Descriptor* d = m->GetDescriptor();
  const pb::Reflection* r = m->GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    if (f->is_repeated()) continue;
    switch (f->cpp_type()) {
      case pb::FieldDescriptor::CPPTYPE_MESSAGE: WriteOutDefaults(r->MutableMessage(m, f)); break;
      case pb::FieldDescriptor::CPPTYPE_INT32: r->SetInt32(m, f, r->GetInt32(*m, f)); break;
      case pb::FieldDescriptor::CPPTYPE_INT64: r->SetInt64(m, f, r->GetInt64(*m, f)); break;
      case pb::FieldDescriptor::CPPTYPE_UINT32: r->SetUInt32(m, f, r->GetUInt32(*m, f)); break;
      case pb::FieldDescriptor::CPPTYPE_UINT64: r->SetUInt64(m, f, r->GetUInt64(*m, f)); break;
      case pb::FieldDescriptor::CPPTYPE_DOUBLE: r->SetDouble(m, f, r->GetDouble(*m, f)); break;
      case pb::FieldDescriptor::CPPTYPE_FLOAT: r->SetFloat(m, f, r->GetFloat(*m, f)); break;
      case pb::FieldDescriptor::CPPTYPE_BOOL: r->SetBool(m, f, r->GetBool(*m, f)); break;
      case pb::FieldDescriptor::CPPTYPE_ENUM: r->SetEnum(m, f, r->GetEnum(*m, f)); break;
      case pb::FieldDescriptor::CPPTYPE_STRING: r->SetString(m, f, r->GetString(*m, f)); break;
    }
  }
}

std::string FieldText(const pb::Message& m, const pb::FieldDescriptor* f) {
  std::string out;
  if (!f->is_repeated()) {
    pb::TextFormat::PrintFieldValueToString(m, f, -1, &out);
    return out;
  }
  const int n = m.GetReflection()->FieldSize(m, f);
  out = "[";
  for (int k = 0; k < n; ++k) {
    std::string v;
    pb::TextFormat::PrintFieldValueToString(m, f, k, &v);
    out += (k > 0 ? ", " : "") + v;
  }
  return out + "]";
}

void Diff(const pb::Message& saved, const pb::Message& given, const std::string& prefix,
          std::vector<InputDifference>* out) {
  const pb::Descriptor* d = saved.GetDescriptor();
  const pb::Reflection* r = saved.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    const std::string path = prefix.empty() ? f->name() : prefix + "." + f->name();
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE && !f->is_repeated()) {
      if (r->HasField(saved, f) || given.GetReflection()->HasField(given, f)) {
        Diff(r->GetMessage(saved, f), given.GetReflection()->GetMessage(given, f), path, out);
      }
      continue;
    }
    const std::string a = FieldText(saved, f), b = FieldText(given, f);
    if (a != b) out->push_back({path, a, b});
  }
}

}  // namespace

Config PolicyInputOf(const Config& config) {
  Config in;
  in.mutable_env()->set_observation(config.env().observation());
  PerceptionConfig* p = in.mutable_perception();
  p->set_pag_kf(config.perception().pag_kf());
  p->set_atrem(config.perception().atrem());
  *p->mutable_filter() = config.perception().filter();
  *p->mutable_fusion() = config.perception().fusion();
  *p->mutable_predictor() = config.perception().predictor();
  WriteOutDefaults(p->mutable_filter());
  WriteOutDefaults(p->mutable_fusion());
  WriteOutDefaults(p->mutable_predictor());
  return in;
}

std::vector<InputDifference> DiffPolicyInput(const Config& saved, const Config& given) {
  std::vector<InputDifference> out;
  Diff(PolicyInputOf(saved), PolicyInputOf(given), "", &out);
  return out;
}

void AdoptPolicyInput(const Config& saved, Config* config) {
  const Config in = PolicyInputOf(saved);
  config->mutable_env()->set_observation(in.env().observation());
  PerceptionConfig* p = config->mutable_perception();
  p->set_pag_kf(in.perception().pag_kf());
  p->set_atrem(in.perception().atrem());
  *p->mutable_filter() = in.perception().filter();
  *p->mutable_fusion() = in.perception().fusion();
  *p->mutable_predictor() = in.perception().predictor();
}

util::Status WritePolicyInput(const std::string& dir, const Config& config) {
  const std::string path = (std::filesystem::path(dir) / kPolicyInputFile).string();
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << "# proto-file: idl/config.proto\n# proto-message: dtd3.config.Config\n"
           "# The settings that make this checkpoint's policy input (docs/TRAINING.md).\n"
        << ToText(PolicyInputOf(config));
    out.close();
    if (!out) return util::Status::Internal("cannot write " + tmp);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return util::Status::Internal("cannot rename " + tmp + " to " + path + ": " + ec.message());
  return util::Status::Ok();
}

util::StatusOr<std::optional<Config>> ReadPolicyInput(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / kPolicyInputFile).string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::optional<Config>();
  try {
    return std::optional<Config>(ParseConfigFile(path));
  } catch (const ConfigError& e) {  // the parser's own error type: the file is not a record
    return util::Status::DataLoss(std::string("policy-input record: ") + e.what());
  }
}

std::vector<InputDifference> ResolvePolicyInput(const Config& saved, const std::vector<std::string>& overrides,
                                                Config* config) {
  const std::vector<InputDifference> diffs = DiffPolicyInput(saved, *config);
  for (const InputDifference& d : diffs) {
    for (const std::string& o : overrides) {
      if (OverrideSets(o, d.field)) {
        throw ConfigError(d.field + " (" + d.given + ", from --set " + o + ") contradicts the checkpoint, whose policy was "
                          "trained with " + d.field + " " + d.saved + "; drop the --set to evaluate it as trained");
      }
    }
  }
  if (!diffs.empty()) AdoptPolicyInput(saved, config);
  return diffs;
}

bool OverrideSets(const std::string& override_text, const std::string& field) {
  std::string path = override_text.substr(0, override_text.find('='));
  const size_t first = path.find_first_not_of(" \t"), last = path.find_last_not_of(" \t");
  path = first == std::string::npos ? "" : path.substr(first, last - first + 1);
  return field == path || (field.size() > path.size() && field.compare(0, path.size(), path) == 0 &&
                           field[path.size()] == '.');
}

}  // namespace dtd3::config
