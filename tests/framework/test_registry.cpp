// Plugin loading: every failure names the file; library handles outlive the objects they made.
#include <gtest/gtest.h>

#include "il/env.h"
#include "il/registry.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
using namespace il::test;

namespace {

std::string load_error(const fs::path& file) {
  try {
    il::load_plugin_file(file);
  } catch (const il::Error& e) {
    return e.what();
  }
  ADD_FAILURE() << file << " loaded";
  return "";
}

void expect_contains(const std::string& s, const std::string& part) {
  EXPECT_NE(s.find(part), std::string::npos) << "'" << part << "' not in: " << s;
}

}  // namespace

TEST(Registry, ListsAndLoadsExamplePlugins) {
  il::PluginRegistry reg({plugin_dir()});
  auto names = reg.available();
  for (auto n : {"point_mass", "reach_controller", "linear", "cem", "evaluator"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  const auto& p = reg.get("point_mass");
  EXPECT_EQ(p.kind(), il::PluginKind::Env);
  ASSERT_NE(p.schema.find("max_steps"), nullptr);
  EXPECT_EQ(std::get<int64_t>(p.schema.find("max_steps")->default_value), 200);
}

TEST(Registry, UnknownNameSuggestsTheClosest) {
  il::PluginRegistry reg({plugin_dir()});
  try {
    reg.get("point_mas");
    FAIL();
  } catch (const il::Error& e) {
    expect_contains(e.what(), "did you mean 'point_mass'");
  }
}

TEST(Registry, RejectsWrongAbiVersion) {
  fs::path f = fs::path(IL_TEST_BAD_PLUGIN_DIR) / "libil_bad_abi.so";
  std::string e = load_error(f);
  expect_contains(e, f.string());
  expect_contains(e, "ABI version");
}

TEST(Registry, RejectsMissingEntryPoint) {
  fs::path f = fs::path(IL_TEST_BAD_PLUGIN_DIR) / "libil_no_entry.so";
  std::string e = load_error(f);
  expect_contains(e, f.string());
  expect_contains(e, "missing the entry point 'il_plugin_descriptor'");
}

TEST(Registry, RejectsFileThatIsNotALibrary) {
  TempDir d;
  write_text(d.path / "libil_text.so", "this is not ELF\n");
  std::string e = load_error(d.path / "libil_text.so");
  expect_contains(e, (d.path / "libil_text.so").string());
  expect_contains(e, "not a shared library");
}

TEST(Registry, RejectsNameMismatch) {
  std::string e = load_error(fs::path(IL_TEST_BAD_PLUGIN_DIR) / "libil_wrong_name.so");
  expect_contains(e, "declares plugin name 'something_else'");
}

TEST(Registry, RejectsDuplicateNames) {
  TempDir a, b;
  fs::copy_file(plugin_dir() / "libil_point_mass.so", a.path / "libil_point_mass.so");
  fs::copy_file(plugin_dir() / "libil_point_mass.so", b.path / "libil_point_mass.so");
  il::PluginRegistry reg({a.path, b.path});
  try {
    reg.get("point_mass");
    FAIL();
  } catch (const il::Error& e) {
    expect_contains(e.what(), "duplicate plugin name 'point_mass'");
    expect_contains(e.what(), (a.path / "libil_point_mass.so").string());
    expect_contains(e.what(), (b.path / "libil_point_mass.so").string());
  }
}

TEST(Registry, LoadAllReportsBrokenFilesWithoutThrowing) {
  TempDir d;
  fs::copy_file(plugin_dir() / "libil_point_mass.so", d.path / "libil_point_mass.so");
  write_text(d.path / "libil_junk.so", "junk");
  il::PluginRegistry reg({d.path});
  std::vector<std::string> errors;
  auto all = reg.load_all(errors);
  ASSERT_EQ(all.size(), 1u);
  ASSERT_EQ(errors.size(), 1u);
  expect_contains(errors[0], "libil_junk.so");
}

TEST(Registry, ObjectsKeepTheirLibraryLoaded) {
  std::shared_ptr<il::Env> env;
  {
    il::PluginRegistry reg({plugin_dir()});
    il::ComponentSpec spec;
    spec.plugin = "point_mass";
    spec.kind = il::PluginKind::Env;
    for (const auto& d : reg.get("point_mass").schema.params()) spec.params.set(d.name, d.default_value);
    env = reg.create_as<il::Env>(spec);
  }  // the registry (and its reference to the library) is gone
  il::ObservationBatch obs(env->observation_space(), 1);
  il::Info info;
  env->reset(1, obs.at(0), info);
  float a[2] = {0.5f, -0.5f};
  auto r = env->step(a, obs.at(0), info);
  EXPECT_LT(r.reward, 0);
}
