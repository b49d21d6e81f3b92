#include "core/subject.h"

#include <cmath>

#include <yaml-cpp/yaml.h>

#include "core/error.h"
#include "core/io.h"

namespace sagitta {
namespace {

enum class Bound { kPositive, kNonNegative, kAny };

double Number(const YAML::Node& node, const std::string& source, const std::string& field,
              Bound bound = Bound::kPositive) {
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    throw InputError(Cat(source, ": field '", field, "': '", node.Scalar(), "' is not a number"));
  }
  if (!std::isfinite(v)) throw InputError(Cat(source, ": field '", field, "' = ", v, ": must be finite"));
  if (bound == Bound::kPositive && v <= 0.0) {
    throw InputError(Cat(source, ": field '", field, "' = ", v, ": must be > 0"));
  }
  if (bound == Bound::kNonNegative && v < 0.0) {
    throw InputError(Cat(source, ": field '", field, "' = ", v, ": must be >= 0"));
  }
  return v;
}

}  // namespace

Subject ReadSubjectYaml(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string text = ReadTextFile(path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(Cat(source, ": invalid YAML at line ", e.mark.line + 1));
  }
  if (!root.IsMap()) throw InputError(Cat(source, ": expected a YAML mapping with 'mass_kg'"));
  if (!root["mass_kg"]) throw InputError(Cat(source, ": missing field 'mass_kg'"));
  Subject s;
  s.mass_kg = Number(root["mass_kg"], source, "mass_kg");
  if (root["height_m"]) s.height_m = Number(root["height_m"], source, "height_m");
  if (const YAML::Node segs = root["segments"]) {
    if (!segs.IsMap()) throw InputError(Cat(source, ": field 'segments' must be a mapping"));
    for (const auto& kv : segs) {
      const std::string name = kv.first.as<std::string>();
      const YAML::Node& n = kv.second;
      const std::string f = "segments." + name;
      if (!n.IsMap()) throw InputError(Cat(source, ": field '", f, "' must be a mapping"));
      SegmentParameters p;
      for (const char* key : {"proximal", "distal"}) {
        if (!n[key]) throw InputError(Cat(source, ": missing field '", f, ".", key, "'"));
      }
      p.proximal = n["proximal"].as<std::string>();
      p.distal = n["distal"].as<std::string>();
      auto opt = [&](const char* key, std::optional<double>* out, Bound bound) {
        if (n[key]) *out = Number(n[key], source, f + "." + key, bound);
      };
      opt("length_m", &p.length_m, Bound::kPositive);
      opt("mass_kg", &p.mass_kg, Bound::kPositive);
      // The paper's Table 1 puts the HAT CM at -0.0355 m (beyond the proximal end), and a foot
      // given by joint centres may have its CM at the ankle (0).
      opt("com_from_proximal_m", &p.com_from_proximal_m, Bound::kAny);
      opt("inertia_kgm2", &p.inertia_kgm2, Bound::kNonNegative);
      s.segments[name] = p;
    }
  }
  return s;
}

void WriteSubjectYaml(const std::filesystem::path& path, const Subject& subject) {
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::BeginMap << YAML::Key << "mass_kg" << YAML::Value << subject.mass_kg;
  if (subject.height_m) out << YAML::Key << "height_m" << YAML::Value << *subject.height_m;
  if (!subject.segments.empty()) {
    out << YAML::Key << "segments" << YAML::Value << YAML::BeginMap;
    for (const auto& [name, p] : subject.segments) {
      out << YAML::Key << name << YAML::Value << YAML::Flow << YAML::BeginMap;
      out << YAML::Key << "proximal" << YAML::Value << p.proximal;
      out << YAML::Key << "distal" << YAML::Value << p.distal;
      auto opt = [&](const char* key, const std::optional<double>& v) {
        if (v) out << YAML::Key << key << YAML::Value << *v;
      };
      opt("length_m", p.length_m);
      opt("mass_kg", p.mass_kg);
      opt("com_from_proximal_m", p.com_from_proximal_m);
      opt("inertia_kgm2", p.inertia_kgm2);
      out << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  AtomicWriteFile(path, std::string(out.c_str()) + "\n");
}

}  // namespace sagitta
