#include "cgdem/io/csv_meta.hpp"

#include "cgdem/io/atomic_file.hpp"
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
  write_file_atomic(csv_meta_path(csv), j.dump(2) + "\n");
}

void write_csv_with_meta(const std::filesystem::path& csv, std::string_view text) {
  std::vector<std::string> description;
  std::size_t pos = 0;
  while (pos < text.size() && text[pos] == '#') {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos + 1, end - pos - 1);
    if (!line.empty() && line.front() == ' ') line.remove_prefix(1);
    description.emplace_back(line);
    pos = end + 1;
  }
  write_file_atomic(csv, text.substr(std::min(pos, text.size())));
  write_csv_meta(csv, description);
}

}  // namespace cgdem
