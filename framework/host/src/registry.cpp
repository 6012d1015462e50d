#include "il/registry.h"

#include <dlfcn.h>
#include <elf.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "il/env.h"
#include "il/error.h"
#include "il/files.h"
#include "il/spec.h"

namespace il {

class Library {
 public:
  explicit Library(void* h) : handle_(h) {}
  ~Library() {
    if (handle_) ::dlclose(handle_);
  }
  void* handle() const { return handle_; }

 private:
  void* handle_;
};

static const char* kPrefix = "libil_";
static const char* kSuffix = ".so";

static std::string plugin_name_of(const fs::path& file) {
  std::string f = file.filename().string();
  if (f.rfind(kPrefix, 0) != 0 || f.size() <= std::strlen(kPrefix) + std::strlen(kSuffix) ||
      f.compare(f.size() - std::strlen(kSuffix), std::strlen(kSuffix), kSuffix) != 0)
    return "";
  return f.substr(std::strlen(kPrefix), f.size() - std::strlen(kPrefix) - std::strlen(kSuffix));
}

std::vector<std::string> LoadedPlugin::outputs() const {
  std::vector<std::string> out;
  if (descriptor->outputs)
    for (auto p = descriptor->outputs; *p; ++p) out.emplace_back(*p);
  return out;
}

// dlopen maps the file and trusts its headers: a truncated library can crash the process with
// SIGBUS when a mapped page lies past the end of the file, and a foreign one gives a cryptic
// message. So the ELF headers are checked against the file first: a 64-bit little-endian shared
// object for this machine, whose program headers and loadable segments all lie inside the file.
static void check_elf(const fs::path& file) {
  const std::string f = file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(f + ": cannot open the plugin file");
  const auto size = static_cast<uint64_t>(fs::file_size(file));
  Elf64_Ehdr eh{};
  in.read(reinterpret_cast<char*>(&eh), sizeof eh);
  if (in.gcount() < 4 || std::memcmp(eh.e_ident, ELFMAG, SELFMAG) != 0)
    throw Error(f + ": not a shared library (no ELF header)");
  if (static_cast<std::size_t>(in.gcount()) < sizeof eh) throw Error(f + ": truncated shared library (ELF header)");
  if (eh.e_ident[EI_CLASS] != ELFCLASS64 || eh.e_ident[EI_DATA] != ELFDATA2LSB)
    throw Error(f + ": not a 64-bit little-endian library (built for another machine?)");
  if (eh.e_type != ET_DYN) throw Error(f + ": not a shared library (ELF type " + std::to_string(eh.e_type) + ")");
#if defined(__x86_64__)
  if (eh.e_machine != EM_X86_64)
    throw Error(f + ": built for another processor (ELF machine " + std::to_string(eh.e_machine) + ")");
#elif defined(__aarch64__)
  if (eh.e_machine != EM_AARCH64)
    throw Error(f + ": built for another processor (ELF machine " + std::to_string(eh.e_machine) + ")");
#endif
  if (eh.e_phentsize != sizeof(Elf64_Phdr) || eh.e_phnum == 0 || eh.e_phnum > 4096 || eh.e_phoff > size ||
      eh.e_phnum * sizeof(Elf64_Phdr) > size - eh.e_phoff)
    throw Error(f + ": truncated or corrupt shared library (program headers)");
  if (eh.e_shnum != 0 && (eh.e_shoff > size || uint64_t(eh.e_shnum) * eh.e_shentsize > size - eh.e_shoff))
    throw Error(f + ": truncated shared library (" + std::to_string(size) + " bytes; its section headers end at " +
                std::to_string(eh.e_shoff + uint64_t(eh.e_shnum) * eh.e_shentsize) + ")");
  std::vector<Elf64_Phdr> ph(eh.e_phnum);
  in.seekg(static_cast<std::streamoff>(eh.e_phoff));
  in.read(reinterpret_cast<char*>(ph.data()), static_cast<std::streamsize>(ph.size() * sizeof(Elf64_Phdr)));
  if (!in) throw Error(f + ": truncated or corrupt shared library (program headers)");
  for (const auto& p : ph)
    if ((p.p_type == PT_LOAD || p.p_type == PT_DYNAMIC) && (p.p_offset > size || p.p_filesz > size - p.p_offset))
      throw Error(f + ": truncated shared library (" + std::to_string(size) + " bytes; a segment ends at " +
                  std::to_string(p.p_offset + p.p_filesz) + ")");
}

std::shared_ptr<const LoadedPlugin> load_plugin_file(const fs::path& file) {
  const std::string f = file.string();
  if (!entry_exists(file)) throw Error(f + ": plugin file does not exist");
  check_input_file(file);  // a FIFO would block the open below, a device never end
  check_elf(file);
  void* h = ::dlopen(f.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) throw Error(f + ": cannot load shared library: " + ::dlerror());
  auto lib = std::make_shared<Library>(h);
  ::dlerror();
  void* sym = ::dlsym(h, IL_PLUGIN_ENTRY_SYMBOL);
  if (!sym)
    throw Error(f + ": not an il plugin: missing the entry point '" IL_PLUGIN_ENTRY_SYMBOL
                    "' (define it with IL_PLUGIN(...) from il/plugin.h)");
  auto entry = reinterpret_cast<il_plugin_entry_fn>(sym);
  const PluginDescriptor* d = entry();
  if (!d) throw Error(f + ": the entry point returned no descriptor");
  if (d->abi_version != IL_PLUGIN_ABI_VERSION)
    throw Error(f + ": plugin ABI version " + std::to_string(d->abi_version) + ", but this runner needs version " +
                std::to_string(IL_PLUGIN_ABI_VERSION) + "; rebuild the plugin against this framework");
  if (d->descriptor_size != sizeof(PluginDescriptor))
    throw Error(f + ": plugin descriptor is " + std::to_string(d->descriptor_size) + " bytes, expected " +
                std::to_string(sizeof(PluginDescriptor)) + "; rebuild the plugin against this framework");
  if (!d->name || !d->create || !d->describe)
    throw Error(f + ": plugin descriptor lacks a name, create or describe function");
  std::string expected = plugin_name_of(file);
  if (d->name != expected)
    throw Error(f + ": declares plugin name '" + std::string(d->name) + "' but the file is named for '" + expected +
                "' (build it with il_add_plugin(" + d->name + " ...))");
  switch (d->kind) {
    case PluginKind::Env:
    case PluginKind::Policy:
    case PluginKind::Algorithm:
    case PluginKind::Evaluator:
    case PluginKind::Report:
      break;
    default:
      throw Error(f + ": unknown plugin kind " + std::to_string(static_cast<uint32_t>(d->kind)));
  }
  auto p = std::make_shared<LoadedPlugin>();
  p->file = fs::absolute(file);
  p->descriptor = d;
  p->library = lib;
  try {
    d->describe(p->schema);
  } catch (const std::exception& e) {
    throw Error(f + ": invalid parameter schema: " + e.what());
  }
  return p;
}

PluginRegistry::PluginRegistry(std::vector<fs::path> search_path) : search_path_(std::move(search_path)) {}

#ifndef IL_PLUGIN_DIR_FROM_BIN  // set by framework/CMakeLists.txt from GNUInstallDirs
#define IL_PLUGIN_DIR_FROM_BIN "../lib/il/plugins"
#endif

static fs::path executable_dir() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : p.parent_path();
}

std::vector<fs::path> PluginRegistry::default_search_path(const std::vector<fs::path>& extra) {
  std::vector<fs::path> path(extra.begin(), extra.end());
  if (const char* env = std::getenv("IL_PLUGIN_PATH")) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':'))
      if (!item.empty()) path.emplace_back(item);
  }
  fs::path exe = executable_dir();
  // Build tree: build/bin/runner and build/plugins. Install tree: bin/runner and the plugin folder
  // of this build's layout (docs/install.md), e.g. lib/x86_64-linux-gnu/il/plugins (Debian's
  // multiarch folder). Both relative to the executable: a moved prefix or a `dpkg -x` root works,
  // and no absolute system folder mixes another install's plugins in.
  for (auto p : {exe / ".." / "plugins", exe / IL_PLUGIN_DIR_FROM_BIN}) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) path.push_back(fs::weakly_canonical(p));
  }
  std::vector<fs::path> unique;
  for (auto& p : path) {
    std::error_code ec;
    auto c = fs::weakly_canonical(p, ec);
    if (ec) c = p;
    if (std::find(unique.begin(), unique.end(), c) == unique.end()) unique.push_back(c);
  }
  return unique;
}

std::vector<std::string> PluginRegistry::available() const {
  std::set<std::string> names;
  for (const auto& dir : search_path_) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      std::string n = plugin_name_of(e.path());
      if (!n.empty()) names.insert(n);
    }
  }
  return {names.begin(), names.end()};
}

std::vector<fs::path> PluginRegistry::files_named(const std::string& name) const {
  std::vector<fs::path> files;
  for (const auto& dir : search_path_) {
    auto f = dir / (kPrefix + name + kSuffix);
    if (entry_exists(f)) files.push_back(f);  // a FIFO or a symlink loop too: loading it says what it is
  }
  return files;
}

const LoadedPlugin& PluginRegistry::get(const std::string& name) {
  for (const auto& p : loaded_)
    if (p->name() == name) return *p;
  auto files = files_named(name);
  if (files.empty()) {
    auto names = available();
    std::string msg = "unknown plugin '" + name + "'";
    std::string near = closest_match(name, names);
    if (!near.empty()) msg += " (did you mean '" + near + "'?)";
    msg += "; available:";
    for (const auto& n : names) msg += " " + n;
    if (names.empty()) msg += " none";
    msg += ". Search path:";
    for (const auto& d : search_path_) msg += " " + d.string();
    throw Error(msg);
  }
  if (files.size() > 1)
    throw Error("duplicate plugin name '" + name + "': " + files[0].string() + " and " + files[1].string() +
                " both provide it; remove one or change the search path");
  loaded_.push_back(load_plugin_file(files[0]));
  return *loaded_.back();
}

std::vector<const LoadedPlugin*> PluginRegistry::load_all(std::vector<std::string>& errors) {
  std::vector<const LoadedPlugin*> out;
  for (const auto& n : available()) {
    try {
      out.push_back(&get(n));
    } catch (const std::exception& e) {
      errors.emplace_back(e.what());
    }
  }
  return out;
}

std::shared_ptr<PluginObject> PluginRegistry::create(const ComponentSpec& spec, const CreateContext& ctx) {
  const LoadedPlugin& p = get(spec.plugin);
  if (p.kind() != spec.kind && !(spec.kind == PluginKind::Algorithm && p.kind() == PluginKind::Evaluator))
    throw Error(spec.loc.str() + ": " + spec.key_path + ": plugin '" + spec.plugin + "' is a " + kind_name(p.kind()) +
                ", expected a " + kind_name(spec.kind));
  PluginObject* raw = nullptr;
  try {
    raw = p.descriptor->create(spec.params, ctx);
  } catch (const SpecError&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(spec.loc.str() + ": " + spec.key_path + ": plugin '" + spec.plugin + "' failed to start: " + e.what());
  }
  if (!raw) throw Error(p.file.string() + ": create() returned null");
  raw->set_component(spec);
  auto lib = p.library;
  // The deleter keeps the library mapped until the object is gone (its vtable and code live there).
  std::shared_ptr<PluginObject> obj(raw, [lib](PluginObject* o) { delete o; });
  // What an env declares is checked once here, so no caller indexes a malformed Box.
  if (auto* env = dynamic_cast<Env*>(raw)) {
    try {
      check_spaces(env->observation_space(), env->action_space(), "env '" + spec.plugin + "'");
    } catch (const std::exception& e) {
      throw Error(spec.loc.str() + ": " + spec.key_path + ": " + e.what());
    }
  }
  return obj;
}

ComponentSpec PluginRegistry::parse_component(const std::string& yaml, PluginKind kind, const std::string& file_label) {
  return component_from_yaml(yaml, kind, file_label, *this);
}

}  // namespace il
