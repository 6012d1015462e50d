// Finding and loading plugins. A plugin NAME lives in a library file libil_NAME.so in one of the
// search-path directories; libraries are dlopen'ed on first use and stay loaded while any object
// they created is alive (each object holds a reference to its library).
#pragma once
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "il/factory.h"
#include "il/plugin.h"

namespace il {

namespace fs = std::filesystem;

class Library;  // a dlopen handle

struct LoadedPlugin {
  fs::path file;
  const PluginDescriptor* descriptor = nullptr;
  Schema schema;
  std::shared_ptr<Library> library;
  std::string name() const { return descriptor->name; }
  PluginKind kind() const { return descriptor->kind; }
  std::vector<std::string> outputs() const;
};

// Loads one library file and checks its descriptor; throws il::Error naming the file when it is
// not a shared library, lacks the entry point, has another ABI version or descriptor size, or
// declares a name other than its file name.
std::shared_ptr<const LoadedPlugin> load_plugin_file(const fs::path& file);

class PluginRegistry : public PluginFactory {
 public:
  explicit PluginRegistry(std::vector<fs::path> search_path);
  // --plugin-path dirs, then $IL_PLUGIN_PATH (colon-separated), then the build/install folders
  // next to the running executable.
  static std::vector<fs::path> default_search_path(const std::vector<fs::path>& extra = {});

  const std::vector<fs::path>& search_path() const { return search_path_; }
  // Plugin names found in the search path (from file names; nothing is loaded).
  std::vector<std::string> available() const;
  // Loads a plugin by name; throws il::Error with a "did you mean" suggestion if unknown, or when
  // two directories hold the same name.
  const LoadedPlugin& get(const std::string& name);
  // Loads everything (for `runner plugins`); problems are returned, not thrown.
  std::vector<const LoadedPlugin*> load_all(std::vector<std::string>& errors);

  // PluginFactory: loads the component's plugin and calls its factory.
  using PluginFactory::create;
  std::shared_ptr<PluginObject> create(const ComponentSpec& spec, const CreateContext& ctx) override;
  ComponentSpec parse_component(const std::string& yaml, PluginKind kind, const std::string& file_label) override;

 private:
  std::vector<fs::path> files_named(const std::string& name) const;
  std::vector<fs::path> search_path_;
  std::vector<std::shared_ptr<const LoadedPlugin>> loaded_;
};

}  // namespace il
