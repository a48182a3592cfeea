#include "common/config/config.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace dtd3::config {
namespace {

namespace pb = google::protobuf;

// Collects the first parse error with its line and column.
class FirstErrorCollector : public pb::io::ErrorCollector {
 public:
  void AddError(int line, pb::io::ColumnNumber column, const std::string& message) override {
    if (error.empty()) {
      error = "line " + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " + message;
    }
  }
  std::string error;
};

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, sep)) parts.push_back(part);
  return parts;
}

std::string Trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t");
  return s.substr(begin, end - begin + 1);
}

[[noreturn]] void BadValue(const std::string& path, const std::string& value, const std::string& rule) {
  throw ConfigError(path + " (" + value + ") " + rule);
}

// Sets (or, for repeated fields, appends) one scalar from its text form.
void SetScalar(pb::Message* msg, const pb::FieldDescriptor* field, const std::string& path, const std::string& raw) {
  const pb::Reflection* refl = msg->GetReflection();
  const std::string value = Trim(raw);
  const bool repeated = field->is_repeated();
  char* end = nullptr;
  errno = 0;
  switch (field->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_DOUBLE:
    case pb::FieldDescriptor::CPPTYPE_FLOAT: {
      const double v = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || errno == ERANGE) BadValue(path, value, "must be a number");
      if (field->cpp_type() == pb::FieldDescriptor::CPPTYPE_DOUBLE) {
        repeated ? refl->AddDouble(msg, field, v) : refl->SetDouble(msg, field, v);
      } else {
        repeated ? refl->AddFloat(msg, field, static_cast<float>(v))
                 : refl->SetFloat(msg, field, static_cast<float>(v));
      }
      return;
    }
    case pb::FieldDescriptor::CPPTYPE_INT32:
    case pb::FieldDescriptor::CPPTYPE_INT64: {
      const long long v = std::strtoll(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || errno == ERANGE) BadValue(path, value, "must be an integer");
      if (field->cpp_type() == pb::FieldDescriptor::CPPTYPE_INT32) {
        if (v < INT32_MIN || v > INT32_MAX) BadValue(path, value, "must fit in 32 bits");
        repeated ? refl->AddInt32(msg, field, static_cast<int32_t>(v))
                 : refl->SetInt32(msg, field, static_cast<int32_t>(v));
      } else {
        repeated ? refl->AddInt64(msg, field, v) : refl->SetInt64(msg, field, v);
      }
      return;
    }
    case pb::FieldDescriptor::CPPTYPE_UINT32:
    case pb::FieldDescriptor::CPPTYPE_UINT64: {
      if (!value.empty() && value[0] == '-') BadValue(path, value, "must be >= 0");
      const unsigned long long v = std::strtoull(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || errno == ERANGE) BadValue(path, value, "must be an unsigned integer");
      if (field->cpp_type() == pb::FieldDescriptor::CPPTYPE_UINT32) {
        if (v > UINT32_MAX) BadValue(path, value, "must fit in 32 bits");
        repeated ? refl->AddUInt32(msg, field, static_cast<uint32_t>(v))
                 : refl->SetUInt32(msg, field, static_cast<uint32_t>(v));
      } else {
        repeated ? refl->AddUInt64(msg, field, v) : refl->SetUInt64(msg, field, v);
      }
      return;
    }
    case pb::FieldDescriptor::CPPTYPE_BOOL: {
      bool v;
      if (value == "true" || value == "1") {
        v = true;
      } else if (value == "false" || value == "0") {
        v = false;
      } else {
        BadValue(path, value, "must be true or false");
      }
      repeated ? refl->AddBool(msg, field, v) : refl->SetBool(msg, field, v);
      return;
    }
    case pb::FieldDescriptor::CPPTYPE_STRING:
      repeated ? refl->AddString(msg, field, value) : refl->SetString(msg, field, value);
      return;
    case pb::FieldDescriptor::CPPTYPE_ENUM: {
      const pb::EnumValueDescriptor* ev = field->enum_type()->FindValueByName(value);
      if (ev == nullptr) {
        std::string names;
        for (int i = 0; i < field->enum_type()->value_count(); ++i) {
          names += (i ? ", " : "") + field->enum_type()->value(i)->name();
        }
        BadValue(path, value, "must be one of " + names);
      }
      repeated ? refl->AddEnum(msg, field, ev) : refl->SetEnum(msg, field, ev);
      return;
    }
    case pb::FieldDescriptor::CPPTYPE_MESSAGE:
      BadValue(path, value, "is a message; set one of its fields (" + path + ".<field>=...)");
  }
}

}  // namespace

Config ParseConfigFile(const std::string& path) {
  Config config;
  if (path.empty()) return config;
  std::ifstream in(path);
  if (!in) throw ConfigError("--config " + path + ": cannot open file");
  std::stringstream text;
  text << in.rdbuf();
  return ParseConfigText(text.str(), path);
}

Config ParseConfigText(const std::string& text, const std::string& source) {
  Config config;
  pb::TextFormat::Parser parser;
  FirstErrorCollector errors;
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(text, &config)) {
    throw ConfigError(source + ": " + (errors.error.empty() ? "parse error" : errors.error));
  }
  return config;
}

void ApplyOverride(const std::string& assignment, Config* config) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set " + assignment + ": expected path=value");
  }
  const std::string path = Trim(assignment.substr(0, eq));
  const std::string value = assignment.substr(eq + 1);
  pb::Message* msg = config;
  const auto parts = Split(path, '.');
  std::string walked;
  for (size_t i = 0; i < parts.size(); ++i) {
    walked += (i ? "." : "") + parts[i];
    const pb::FieldDescriptor* field = msg->GetDescriptor()->FindFieldByName(parts[i]);
    if (field == nullptr) {
      throw ConfigError("--set " + path + ": unknown field '" + walked + "'");
    }
    const bool last = i + 1 == parts.size();
    if (field->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      if (last || field->is_repeated()) {
        BadValue(path, value, "is a message; set one of its fields");
      }
      msg = msg->GetReflection()->MutableMessage(msg, field);
      continue;
    }
    if (!last) throw ConfigError("--set " + path + ": '" + walked + "' is not a message");
    if (field->is_repeated()) {
      msg->GetReflection()->ClearField(msg, field);
      if (!Trim(value).empty()) {
        for (const auto& item : Split(value, ',')) SetScalar(msg, field, path, item);
      }
    } else {
      SetScalar(msg, field, path, value);
    }
  }
}

void ResolveDefaults(Config* config) {
  const auto kind = config->agent().kind();
  if (!config->replay().has_sampler() && (kind == AgentConfig::ITD3 || kind == AgentConfig::DYNAMIC_TD3)) {
    config->mutable_replay()->set_sampler(ReplayConfig::PRIORITIZED);  // the kind's own sampler
  }
  if (!config->agent().has_network()) {
    // The set encoder reads the body-frame slot fields only EGOCENTRIC has.
    config->mutable_agent()->set_network(config->env().observation() == EnvConfig::EGOCENTRIC ? AgentConfig::SET_ENCODER
                                                                                              : AgentConfig::MLP);
  }
}

Config LoadConfig(const std::string& path, const std::vector<std::string>& overrides) {
  Config config = ParseConfigFile(path);
  for (const auto& o : overrides) ApplyOverride(o, &config);
  ResolveDefaults(&config);
  Validate(config);
  return config;
}

std::string ToText(const Config& config) {
  std::string out;
  pb::TextFormat::Printer printer;
  printer.PrintToString(config, &out);
  return out;
}

}  // namespace dtd3::config
