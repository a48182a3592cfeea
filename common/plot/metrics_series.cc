#include "common/plot/metrics_series.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <utility>

namespace dtd3::plot {
namespace {

// A JSON value; just enough for the status lines.
struct Json {
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };
  Kind kind = Kind::kNull;
  double number = 0;
  std::string text;
  std::vector<Json> items;
  std::vector<std::pair<std::string, Json>> fields;

  const Json* Find(const std::string& key) const {
    for (const auto& [k, v] : fields) {
      if (k == key) return &v;
    }
    return nullptr;
  }
};

struct ParseFailure {
  size_t column;  // 1-based
  std::string what;
};

// Recursive descent over one line. Accepts, besides strict JSON, the tokens
// nan, -nan, inf and -inf as numbers: printf writes them for non-finite
// doubles and the roles format their status with printf.
class JsonParser {
 public:
  explicit JsonParser(const std::string& s) : s_(s) {}

  Json ParseDocument() {
    SkipSpace();
    Json v = Value(0);
    SkipSpace();
    if (pos_ != s_.size()) Fail("unexpected " + Found() + " after the JSON value");
    return v;
  }

 private:
  static constexpr int kMaxDepth = 32;

  [[noreturn]] void Fail(const std::string& what) const { throw ParseFailure{pos_ + 1, what}; }

  std::string Found() const {
    if (pos_ >= s_.size()) return "end of line";
    const unsigned char c = static_cast<unsigned char>(s_[pos_]);
    if (c < 0x20 || c >= 0x7f) return "byte 0x" + Hex(c);
    return std::string("'") + static_cast<char>(c) + "'";
  }

  static std::string Hex(unsigned c) {
    const char* digits = "0123456789abcdef";
    return {digits[(c >> 4) & 15], digits[c & 15]};
  }

  void SkipSpace() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\r' || s_[pos_] == '\n')) ++pos_;
  }

  bool Consume(const char* word) {
    const size_t n = std::char_traits<char>::length(word);
    if (s_.compare(pos_, n, word) != 0) return false;
    pos_ += n;
    return true;
  }

  Json Value(int depth) {
    if (depth > kMaxDepth) Fail("nested more than " + std::to_string(kMaxDepth) + " levels deep");
    if (pos_ >= s_.size()) Fail("expected a value, found end of line");
    Json v;
    switch (s_[pos_]) {
      case '{':
        return Object(depth);
      case '[':
        return Array(depth);
      case '"':
        v.kind = Json::Kind::kString;
        v.text = String();
        return v;
      case 't':
      case 'f':
        v.kind = Json::Kind::kBool;
        if (Consume("true")) {
          v.number = 1;
          return v;
        }
        if (Consume("false")) return v;
        break;
      case 'n':
        if (Consume("null")) return v;
        if (Consume("nan")) return Number(std::numeric_limits<double>::quiet_NaN());
        break;
      case 'i':
        if (Consume("inf")) return Number(std::numeric_limits<double>::infinity());
        break;
      default:
        if (s_[pos_] == '-' || (s_[pos_] >= '0' && s_[pos_] <= '9')) return NumberToken();
    }
    Fail("expected a value, found " + Found());
  }

  static Json Number(double x) {
    Json v;
    v.kind = Json::Kind::kNumber;
    v.number = x;
    return v;
  }

  Json NumberToken() {
    const size_t start = pos_;
    if (s_[pos_] == '-') {
      ++pos_;
      if (Consume("nan")) return Number(std::numeric_limits<double>::quiet_NaN());
      if (Consume("inf")) return Number(-std::numeric_limits<double>::infinity());
    }
    auto digits = [&] {
      const size_t from = pos_;
      while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') ++pos_;
      return pos_ - from;
    };
    if (pos_ < s_.size() && s_[pos_] == '0') {
      ++pos_;
    } else if (digits() == 0) {
      Fail("expected a digit, found " + Found());
    }
    if (pos_ < s_.size() && s_[pos_] == '.') {
      ++pos_;
      if (digits() == 0) Fail("expected a digit after '.', found " + Found());
    }
    if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) ++pos_;
      if (digits() == 0) Fail("expected a digit in the exponent, found " + Found());
    }
    double x = 0;
    const auto [end, ec] = std::from_chars(s_.data() + start, s_.data() + pos_, x);
    if (ec == std::errc::result_out_of_range) {
      x = s_[start] == '-' ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    } else if (ec != std::errc() || end != s_.data() + pos_) {
      pos_ = start;
      Fail("bad number");
    }
    return Number(x);
  }

  std::string String() {
    ++pos_;  // opening quote
    std::string out;
    while (true) {
      if (pos_ >= s_.size()) Fail("unterminated string");
      const char c = s_[pos_];
      if (c == '"') {
        ++pos_;
        return out;
      }
      if (static_cast<unsigned char>(c) < 0x20) Fail("control character " + Found() + " in a string");
      if (c != '\\') {
        out += c;
        ++pos_;
        continue;
      }
      ++pos_;
      if (pos_ >= s_.size()) Fail("unterminated string");
      const char e = s_[pos_++];
      switch (e) {
        case '"':
        case '\\':
        case '/':
          out += e;
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          unsigned code = 0;
          for (int i = 0; i < 4; ++i, ++pos_) {
            const char h = pos_ < s_.size() ? s_[pos_] : '\0';
            const int d = h >= '0' && h <= '9'   ? h - '0'
                          : h >= 'a' && h <= 'f' ? h - 'a' + 10
                          : h >= 'A' && h <= 'F' ? h - 'A' + 10
                                                 : -1;
            if (d < 0) Fail("expected 4 hex digits after \\u, found " + Found());
            code = code * 16 + static_cast<unsigned>(d);
          }
          // UTF-8 of the code unit (surrogates are kept as they are).
          if (code < 0x80) {
            out += static_cast<char>(code);
          } else if (code < 0x800) {
            out += static_cast<char>(0xc0 | (code >> 6));
            out += static_cast<char>(0x80 | (code & 0x3f));
          } else {
            out += static_cast<char>(0xe0 | (code >> 12));
            out += static_cast<char>(0x80 | ((code >> 6) & 0x3f));
            out += static_cast<char>(0x80 | (code & 0x3f));
          }
          break;
        }
        default:
          --pos_;
          Fail(std::string("unknown escape \\") + e);
      }
    }
  }

  Json Object(int depth) {
    Json v;
    v.kind = Json::Kind::kObject;
    ++pos_;  // '{'
    SkipSpace();
    if (pos_ < s_.size() && s_[pos_] == '}') {
      ++pos_;
      return v;
    }
    while (true) {
      SkipSpace();
      if (pos_ >= s_.size() || s_[pos_] != '"') Fail("expected a quoted key, found " + Found());
      std::string key = String();
      SkipSpace();
      if (pos_ >= s_.size() || s_[pos_] != ':') Fail("expected ':' after key \"" + key + "\", found " + Found());
      ++pos_;
      SkipSpace();
      v.fields.emplace_back(std::move(key), Value(depth + 1));
      SkipSpace();
      if (pos_ < s_.size() && s_[pos_] == ',') {
        ++pos_;
        continue;
      }
      if (pos_ < s_.size() && s_[pos_] == '}') {
        ++pos_;
        return v;
      }
      Fail("expected ',' or '}' in an object, found " + Found());
    }
  }

  Json Array(int depth) {
    Json v;
    v.kind = Json::Kind::kArray;
    ++pos_;  // '['
    SkipSpace();
    if (pos_ < s_.size() && s_[pos_] == ']') {
      ++pos_;
      return v;
    }
    while (true) {
      SkipSpace();
      v.items.push_back(Value(depth + 1));
      SkipSpace();
      if (pos_ < s_.size() && s_[pos_] == ',') {
        ++pos_;
        continue;
      }
      if (pos_ < s_.size() && s_[pos_] == ']') {
        ++pos_;
        return v;
      }
      Fail("expected ',' or ']' in an array, found " + Found());
    }
  }

  const std::string& s_;
  size_t pos_ = 0;
};

struct Record {
  double time_ns = 0;
  std::string role;
  uint32_t id = 0;
  std::vector<std::pair<std::string, double>> numbers;  // the status's numeric fields, in order

  const double* Number(const std::string& key) const {
    for (const auto& [k, v] : numbers) {
      if (k == key) return &v;
    }
    return nullptr;
  }
};

// The record of one status line, or a reason why the line has none.
bool ToRecord(const Json& doc, Record* r, std::string* why) {
  if (doc.kind != Json::Kind::kObject) {
    *why = "not a JSON object";
    return false;
  }
  const Json* time = doc.Find("time_ns");
  const Json* role = doc.Find("role");
  const Json* id = doc.Find("id");
  const Json* status = doc.Find("status");
  if (time == nullptr || time->kind != Json::Kind::kNumber || !std::isfinite(time->number)) {
    *why = "no numeric \"time_ns\"";
    return false;
  }
  if (role == nullptr || role->kind != Json::Kind::kString) {
    *why = "no string \"role\"";
    return false;
  }
  if (id == nullptr || id->kind != Json::Kind::kNumber || !(id->number >= 0) || id->number > 4294967295.0 ||
      id->number != std::floor(id->number)) {
    *why = "no \"id\" that is a non-negative integer";
    return false;
  }
  if (status == nullptr || status->kind != Json::Kind::kObject) {
    *why = "no object \"status\"";
    return false;
  }
  if (role->text != "actor" && role->text != "learner" && role->text != "replay") {
    *why = "unknown role '" + role->text + "'";
    return false;
  }
  r->time_ns = time->number;
  r->role = role->text;
  r->id = static_cast<uint32_t>(id->number);
  for (const auto& [k, v] : status->fields) {
    if (v.kind == Json::Kind::kNumber) r->numbers.emplace_back(k, v.number);
  }
  if (r->role == "actor" && r->Number("env_steps") == nullptr) {
    *why = "actor status without a numeric \"env_steps\"";
    return false;
  }
  return true;
}

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// See the header: points the learner reports as 0 before it has data.
bool LearnerPointMeaningful(const Record& r, const std::string& field) {
  const bool per_episode = field.rfind("episode_", 0) == 0 || EndsWith(field, "_rate") || field == "mean_speed_mps";
  if (per_episode) {
    const double* episodes = r.Number("episodes");
    return episodes == nullptr || *episodes > 0;
  }
  if (field == "mean_q" || field == "critic_loss" || field == "actor_loss") {
    const double* updates = r.Number("updates");
    return updates == nullptr || *updates > 0;
  }
  return true;
}

struct ActorState {
  double base = 0;  // env steps counted before restarts
  double env_steps = 0;
  std::map<std::string, double> latest;
};

}  // namespace

RunMetrics ParseMetrics(std::istream& in, const std::string& name) {
  RunMetrics m;
  std::vector<Record> records;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    ++m.lines;
    Json doc;
    try {
      doc = JsonParser(line).ParseDocument();
    } catch (const ParseFailure& f) {
      throw MetricsError(name + " line " + std::to_string(line_no) + ": malformed JSON at column " +
                         std::to_string(f.column) + ": " + f.what);
    }
    Record r;
    std::string why;
    if (!ToRecord(doc, &r, &why)) {
      if (m.skipped++ == 0) {
        m.first_skipped_line = line_no;
        m.first_skipped_reason = why;
      }
      continue;
    }
    records.push_back(std::move(r));
  }
  if (in.bad()) throw MetricsError(name + ": read error after line " + std::to_string(line_no));
  if (m.lines == 0) throw MetricsError(name + ": empty (no status lines)");
  if (records.empty()) {
    throw MetricsError(name + ": none of its " + std::to_string(m.lines) + " lines is a status (first: line " +
                       std::to_string(m.first_skipped_line) + ", " + m.first_skipped_reason + ")");
  }

  std::stable_sort(records.begin(), records.end(),
                   [](const Record& a, const Record& b) { return a.time_ns < b.time_ns; });
  std::map<uint32_t, ActorState> actors;
  auto push = [&m](Series* s, double x, double y) {
    if (!std::isfinite(y)) {
      ++m.non_finite_values;
      return;
    }
    s->x.push_back(x);
    s->y.push_back(y);
  };
  for (const Record& r : records) {
    if (r.role == "replay") {
      ++m.replay_records;
    } else if (r.role == "actor") {
      ++m.actor_records;
      ActorState& a = actors[r.id];
      const double steps = *r.Number("env_steps");
      if (steps < a.env_steps) a.base += a.env_steps;  // the actor restarted from 0
      a.env_steps = steps;
      for (const auto& [k, v] : r.numbers) a.latest[k] = v;
      m.total_env_steps = 0;
      for (const auto& [id, s] : actors) m.total_env_steps += s.base + s.env_steps;
      for (const auto& [k, v] : r.numbers) {
        double sum = 0;
        if (k == "env_steps") {
          sum = m.total_env_steps;
        } else {
          for (const auto& [id, s] : actors) {
            const auto it = s.latest.find(k);
            if (it != s.latest.end()) sum += it->second;
          }
        }
        push(&m.actor_sum[k], m.total_env_steps, sum);
      }
    } else {
      ++m.learner_records;
      auto& fields = m.learner[r.id];
      for (const auto& [k, v] : r.numbers) {
        Series& s = fields[k];  // present even if it has no point yet
        if (LearnerPointMeaningful(r, k)) push(&s, m.total_env_steps, v);
      }
    }
  }
  return m;
}

RunMetrics LoadMetricsFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw MetricsError(path + ": cannot open (does it exist?)");
  return ParseMetrics(in, path);
}

}  // namespace dtd3::plot
