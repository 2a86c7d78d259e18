#include <tessera/output.h>

#include <cstdio>

#include "output/atomic_file.h"

namespace tessera {

Status writeStatsJson(const std::filesystem::path& path, const std::string& json) {
  Expected<AtomicFile> file = AtomicFile::create(path);
  if (!file) return file.error();
  if (std::fwrite(json.data(), 1, json.size(), file->stream()) != json.size())
    return file->error("write failed");
  return file->commit();
}

}  // namespace tessera
