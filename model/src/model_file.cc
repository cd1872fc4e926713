#include "mobman/model/model_file.h"

#include <yaml-cpp/yaml.h>

#include "mobman/model/errors.h"

namespace mobman {

struct ArmModelFileWriter::Impl {
  std::string comment;
  YAML::Emitter y;
  int open = 0;  // maps and sequences opened inside the top-level map
  bool closed = false;
};

ArmModelFileWriter::ArmModelFileWriter(const std::string& comment)
    : impl_(std::make_unique<Impl>()) {
  impl_->comment = comment;
  impl_->y.SetDoublePrecision(17);
  impl_->y << YAML::BeginMap;
}

ArmModelFileWriter::~ArmModelFileWriter() = default;

void ArmModelFileWriter::joints(const std::vector<std::string>& names) { list("joints", names); }

void ArmModelFileWriter::standardParameters(const Eigen::VectorXd& pi) {
  list("standard_parameters", pi);
}

void ArmModelFileWriter::beginMotors(const std::string& key) { beginMap(key); }

void ArmModelFileWriter::motor(const std::string& joint,
                               const std::vector<std::pair<std::string, double>>& constants) {
  YAML::Emitter& y = impl_->y;
  y << YAML::Key << joint << YAML::Value << YAML::Flow << YAML::BeginMap;
  for (const auto& [name, v] : constants) y << YAML::Key << name << YAML::Value << v;
  y << YAML::EndMap;
}

void ArmModelFileWriter::endMotors() { endMap(); }

void ArmModelFileWriter::scalar(const std::string& key, const std::string& value) {
  impl_->y << YAML::Key << key << YAML::Value << value;
}
void ArmModelFileWriter::scalar(const std::string& key, const char* value) {
  impl_->y << YAML::Key << key << YAML::Value << value;
}
void ArmModelFileWriter::scalar(const std::string& key, double value) {
  impl_->y << YAML::Key << key << YAML::Value << value;
}
void ArmModelFileWriter::scalar(const std::string& key, long value) {
  impl_->y << YAML::Key << key << YAML::Value << value;
}
void ArmModelFileWriter::scalar(const std::string& key, int value) {
  impl_->y << YAML::Key << key << YAML::Value << value;
}
void ArmModelFileWriter::scalar(const std::string& key, bool value) {
  impl_->y << YAML::Key << key << YAML::Value << value;
}

void ArmModelFileWriter::list(const std::string& key, const std::vector<std::string>& values) {
  impl_->y << YAML::Key << key << YAML::Value << YAML::Flow << values;
}
void ArmModelFileWriter::list(const std::string& key, const std::vector<double>& values) {
  impl_->y << YAML::Key << key << YAML::Value << YAML::Flow << values;
}
void ArmModelFileWriter::list(const std::string& key, const Eigen::VectorXd& values) {
  list(key, std::vector<double>(values.data(), values.data() + values.size()));
}

void ArmModelFileWriter::beginMap(const std::string& key) {
  impl_->y << YAML::Key << key << YAML::Value << YAML::BeginMap;
  ++impl_->open;
}

void ArmModelFileWriter::endMap() {
  impl_->y << YAML::EndMap;
  --impl_->open;
}

void ArmModelFileWriter::flowMap(const std::string& key,
                                 const std::pair<std::string, std::string>& first,
                                 const std::vector<std::pair<std::string, double>>& values) {
  YAML::Emitter& y = impl_->y;
  y << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginMap;
  y << YAML::Key << first.first << YAML::Value << first.second;
  for (const auto& [name, v] : values) y << YAML::Key << name << YAML::Value << v;
  y << YAML::EndMap;
}

void ArmModelFileWriter::beginSequence(const std::string& key) {
  impl_->y << YAML::Key << key << YAML::Value << YAML::BeginSeq;
  ++impl_->open;
}

void ArmModelFileWriter::item(const std::pair<std::string, std::string>& first,
                              const std::vector<std::pair<std::string, double>>& values) {
  YAML::Emitter& y = impl_->y;
  y << YAML::Flow << YAML::BeginMap << YAML::Key << first.first << YAML::Value << first.second;
  for (const auto& [name, v] : values) y << YAML::Key << name << YAML::Value << v;
  y << YAML::EndMap;
}

void ArmModelFileWriter::endSequence() {
  impl_->y << YAML::EndSeq;
  --impl_->open;
}

std::string ArmModelFileWriter::text() {
  if (impl_->open != 0)
    throw InputError("ArmModelFileWriter: " + std::to_string(impl_->open) +
                     " map(s) or sequence(s) left open");
  if (!impl_->closed) impl_->y << YAML::EndMap;
  impl_->closed = true;
  return "# " + impl_->comment + "\n" + impl_->y.c_str() + "\n";
}

}  // namespace mobman
