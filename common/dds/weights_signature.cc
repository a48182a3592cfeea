#include "common/dds/weights_signature.h"

#include <fcntl.h>
#include <openssl/core_names.h>
#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/params.h>
#include <openssl/rand.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <stdexcept>

#include "common/config/config.h"
#include "common/util/check.h"

namespace dtd3::dds {

namespace {

constexpr const char* kField = "transport.weights_key_file";

// One HMAC-SHA256 computation (OpenSSL 3's EVP_MAC).
class Hmac {
 public:
  explicit Hmac(const std::vector<uint8_t>& key) {
    mac_ = EVP_MAC_fetch(nullptr, "HMAC", nullptr);
    ctx_ = mac_ != nullptr ? EVP_MAC_CTX_new(mac_) : nullptr;
    char digest[] = "SHA256";
    const OSSL_PARAM params[] = {OSSL_PARAM_construct_utf8_string(OSSL_MAC_PARAM_DIGEST, digest, 0),
                                 OSSL_PARAM_construct_end()};
    if (ctx_ == nullptr || EVP_MAC_init(ctx_, key.data(), key.size(), params) != 1) {
      throw std::runtime_error("OpenSSL HMAC-SHA256 is not available");
    }
  }
  ~Hmac() {
    EVP_MAC_CTX_free(ctx_);
    EVP_MAC_free(mac_);
  }
  Hmac(const Hmac&) = delete;
  Hmac& operator=(const Hmac&) = delete;

  void Add(const void* data, size_t n) { EVP_MAC_update(ctx_, static_cast<const unsigned char*>(data), n); }
  template <typename T>
  void AddValue(T v) {
    Add(&v, sizeof v);  // host byte order: every supported host is little-endian
  }
  void Finish(uint8_t* out, size_t n) {
    size_t written = 0;
    if (EVP_MAC_final(ctx_, out, &written, n) != 1 || written != n) throw std::runtime_error("HMAC failed");
  }

 private:
  EVP_MAC* mac_ = nullptr;
  EVP_MAC_CTX* ctx_ = nullptr;
};

}  // namespace

WeightsKey::WeightsKey(std::vector<uint8_t> bytes) : key_(std::move(bytes)) {
  DTD3_CHECK(key_.size() >= kMinBytes) << "a weights key needs at least " << kMinBytes << " bytes";
}

WeightsKey WeightsKey::FromFile(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    throw config::ConfigError(std::string(kField) + " (\"" + path + "\") cannot be read: " + std::strerror(errno) +
                              " (dtd3 launch writes <run_dir>/weights.key; give roles started by hand that file)");
  }
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    throw config::ConfigError(std::string(kField) + " (\"" + path +
                              "\") must be readable by its owner only (chmod 600): anyone who reads it can sign "
                              "weights");
  }
  std::ifstream in(path, std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.eof() && in.fail()) throw config::ConfigError(std::string(kField) + " (\"" + path + "\") cannot be read");
  if (bytes.size() < kMinBytes) {
    throw config::ConfigError(std::string(kField) + " (\"" + path + "\") holds " + std::to_string(bytes.size()) +
                              " bytes; a key needs at least " + std::to_string(kMinBytes));
  }
  return WeightsKey(std::move(bytes));
}

void WeightsKey::Create(const std::string& path) {
  uint8_t key[kMinBytes];
  if (RAND_bytes(key, sizeof key) != 1) throw std::runtime_error("no random bytes for a weights key");
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
  const bool ok = write(fd, key, sizeof key) == static_cast<ssize_t>(sizeof key);
  OPENSSL_cleanse(key, sizeof key);
  if (close(fd) != 0 || !ok) throw std::runtime_error("cannot write " + path);
}

void WeightsKey::Mac(const wire::Weights& w, uint8_t out[kSignatureBytes]) const {
  Hmac h(key_);
  h.Add("dtd3weights1", 12);  // the format of what is signed
  h.AddValue<uint32_t>(w.learner_id());
  h.AddValue<uint64_t>(w.incarnation());
  h.AddValue<uint64_t>(w.version());
  h.AddValue<uint64_t>(w.learner_step());
  h.AddValue<uint64_t>(w.atrem_step());
  h.AddValue<uint64_t>(w.publish_time_ns());
  h.AddValue<uint64_t>(w.parts().size());
  for (const wire::WeightsPart& p : w.parts()) {
    h.AddValue<uint64_t>(p.name().size());
    h.Add(p.name().data(), p.name().size());
    h.AddValue<uint64_t>(p.layout_hash());
    h.AddValue<uint64_t>(p.params().size());
    h.Add(p.params().data(), p.params().size() * sizeof(float));
  }
  h.Finish(out, kSignatureBytes);
}

void WeightsKey::Sign(wire::Weights* w) const {
  uint8_t mac[kSignatureBytes];
  Mac(*w, mac);
  w->signature().assign(mac, mac + kSignatureBytes);
}

bool WeightsKey::Verifies(const wire::Weights& w) const {
  if (w.signature().size() != kSignatureBytes) return false;
  uint8_t mac[kSignatureBytes];
  Mac(w, mac);
  return CRYPTO_memcmp(mac, w.signature().data(), kSignatureBytes) == 0;
}

}  // namespace dtd3::dds
