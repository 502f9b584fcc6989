#include "terramap/io/params_yaml.hpp"

#include <sstream>

#include <yaml-cpp/yaml.h>

#include "terramap/core/error.hpp"

namespace terramap::io {

struct ParamsYaml::Impl {
  std::vector<std::pair<std::string, YAML::Node>> entries;
  /// A key given twice is a program error (a YAML reader would keep one of them silently).
  void put(const std::string& key, const YAML::Node& n) {
    for (const auto& e : entries)
      if (e.first == key) throw Error("params.yaml: the key '" + key + "' is written twice");
    entries.emplace_back(key, n);
  }
};

ParamsYaml::ParamsYaml() : impl_(std::make_unique<Impl>()) {}
ParamsYaml::~ParamsYaml() = default;
ParamsYaml::ParamsYaml(ParamsYaml&&) noexcept = default;
ParamsYaml& ParamsYaml::operator=(ParamsYaml&&) noexcept = default;

namespace {

std::string realText(double v) {
  std::ostringstream o;
  o.precision(10);
  o << v;
  return o.str();
}

}  // namespace

void ParamsYaml::add(const std::string& key, const std::string& value) {
  impl_->put(key, YAML::Node(value));
}

void ParamsYaml::add(const std::string& key, double v) { add(key, realText(v)); }

void ParamsYaml::addBool(const std::string& key, bool v) { add(key, v ? "true" : "false"); }

void ParamsYaml::addList(const std::string& key, const std::vector<std::string>& items) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (const auto& i : items) n.push_back(i);
  n.SetStyle(YAML::EmitterStyle::Flow);
  impl_->put(key, n);
}

void ParamsYaml::addList(const std::string& key, const std::vector<double>& items) {
  std::vector<std::string> t;
  for (double v : items) t.push_back(realText(v));
  addList(key, t);
}

void ParamsYaml::addYaml(const std::string& key, const std::string& flow) {
  YAML::Node n = YAML::Load(flow);
  n.SetStyle(YAML::EmitterStyle::Flow);
  impl_->put(key, n);
}

void ParamsYaml::add(const SettingInfo& s, const SettingValue& v) {
  if (const auto* b = std::get_if<bool>(&v)) addBool(s.key, *b);
  else if (const auto* i = std::get_if<int64_t>(&v)) add(s.key, std::to_string(*i));
  else if (const auto* d = std::get_if<double>(&v)) add(s.key, *d);
  else if (const auto* c = std::get_if<std::string>(&v)) add(s.key, *c);
  else if (const auto* r = std::get_if<std::vector<double>>(&v)) addList(s.key, *r);
  else if (const auto* n = std::get_if<std::vector<std::string>>(&v)) addList(s.key, *n);
}

void ParamsYaml::addSection(const std::string& key, const ParamsYaml& inner) {
  YAML::Node n(YAML::NodeType::Map);
  for (const auto& [k, v] : inner.impl_->entries) n[k] = v;
  impl_->put(key, n);
}

std::string ParamsYaml::text() const {
  YAML::Emitter e;
  e << YAML::BeginMap;
  for (const auto& [k, n] : impl_->entries) e << YAML::Key << k << YAML::Value << n;
  e << YAML::EndMap;
  return impl_->entries.empty() ? std::string() : std::string(e.c_str()) + "\n";
}

}  // namespace terramap::io
