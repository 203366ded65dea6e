#include "cgdem/io/csv_meta.hpp"

#include "cgdem/io/atomic_file.hpp"
#include "cgdem/io/json_text.hpp"
#include "cgdem/version.hpp"

namespace cgdem {

std::filesystem::path csv_meta_path(const std::filesystem::path& csv) {
  std::filesystem::path p = csv;
  p.replace_extension(".meta.json");
  return p;
}

void write_csv_meta(const std::filesystem::path& csv, const std::vector<std::string>& description,
                    const nlohmann::ordered_json& extra) {
  nlohmann::ordered_json j;
  j["program"] = "cgdem";
  j["version"] = kVersion;
  j["file"] = csv.filename().string();
  j["description"] = description;
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  write_file_atomic(csv_meta_path(csv), json_text(j));
}

}  // namespace cgdem
