#include "spec_compose.h"

#include <algorithm>
#include <vector>

#include "il/files.h"
#include "il/spec.h"

namespace il::detail {

namespace fs = std::filesystem;

YAML::Node parse_yaml(const std::string& text, const std::string& label) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw SpecErrors({SpecError(SourceLoc{label, e.mark.line + 1, e.mark.column + 1}, "", "malformed YAML: " + e.msg)});
  }
}

namespace {

// yaml-cpp keeps both entries of a repeated key and lookups see only the first: a repeated key
// is almost always an editing mistake that would silently ignore a value, so it is an error.
// The walk also bounds the spec's expanded size: an alias inside its own anchor (`env: &e {env:
// *e}`) makes a cyclic node graph, and aliases of aliases an exponentially large one, which every
// later pass (validation, the resolved spec) would walk without end.
constexpr int kMaxSpecDepth = 64;
constexpr std::size_t kMaxSpecNodes = 100000;
void check_duplicate_keys(const YAML::Node& n, const std::string& label, std::vector<SpecError>& errors,
                          int depth = 0) {
  static thread_local std::size_t visits = 0;
  if (depth == 0) visits = 0;
  if (visits > kMaxSpecNodes) return;  // reported already
  if (++visits > kMaxSpecNodes || depth > kMaxSpecDepth) {
    errors.emplace_back(SourceLoc{label, n.Mark().line + 1, n.Mark().column + 1}, "",
                        "the spec nests deeper than " + std::to_string(kMaxSpecDepth) +
                            " levels or expands to more than " + std::to_string(kMaxSpecNodes) +
                            " values (an alias inside its own anchor, or aliases of aliases?)");
    visits = kMaxSpecNodes + 1;  // stops the whole walk
    return;
  }
  if (n.IsMap()) {
    std::vector<std::string> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string k = it->first.IsScalar() ? it->first.Scalar() : std::string();
      if (it->first.IsScalar() && std::find(seen.begin(), seen.end(), k) != seen.end())
        errors.emplace_back(SourceLoc{label, it->first.Mark().line + 1, it->first.Mark().column + 1}, k,
                            "duplicate key '" + k + "': each key may appear once in a mapping");
      seen.push_back(k);
      check_duplicate_keys(it->second, label, errors, depth + 1);
      if (visits > kMaxSpecNodes) return;
    }
  } else if (n.IsSequence()) {
    for (const auto& e : n) {
      check_duplicate_keys(e, label, errors, depth + 1);
      if (visits > kMaxSpecNodes) return;
    }
  }
}

std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

bool under(const std::string& key, const std::string& prefix) {
  if (prefix.empty()) return true;
  return key.size() >= prefix.size() && key.compare(0, prefix.size(), prefix) == 0 &&
         (key.size() == prefix.size() || key[prefix.size()] == '.' || key[prefix.size()] == '[');
}

SourceLoc at(const std::string& label, const YAML::Node& n) {
  if (!n.IsDefined() || n.Mark().line < 0) return SourceLoc{label, -1, -1};
  return SourceLoc{label, n.Mark().line + 1, n.Mark().column + 1};
}

using Origin = std::map<std::string, SourceLoc>;

void erase_under(Origin& o, const std::string& path) {
  for (auto it = o.lower_bound(path); it != o.end() && it->first.compare(0, path.size(), path) == 0;)
    it = under(it->first, path) ? o.erase(it) : std::next(it);
}

// A value and where its parts come from.
struct Tree {
  YAML::Node node;
  Origin origin;  // always has an entry for the tree's own path
  bool changed = false;
};

// `src`'s value at `key`, with the origins under it.
Tree subtree(const Tree& src, const std::string& key, const std::string& path) {
  Tree t;
  const YAML::Node& n = src.node;
  t.node.reset(n[key]);
  bool exact = false;
  const SourceLoc* o = origin_of(src.origin, path, &exact);
  t.origin[path] = SourceLoc{o ? o->file : std::string(), exact ? o->line : -1, exact ? o->column : -1};
  for (auto it = src.origin.lower_bound(path); it != src.origin.end(); ++it) {
    if (it->first.compare(0, path.size(), path) != 0) break;
    if (under(it->first, path)) t.origin[it->first] = it->second;
  }
  return t;
}

// dst[key] = value without touching the node dst[key] was: yaml-cpp's assignment to an existing
// entry rewrites that node in place, and with it every alias of it elsewhere in the spec.
// The key is set as the node `key` (not its text), which keeps its position for messages.
void set_key(YAML::Node dst, const YAML::Node& key, const YAML::Node& value) {
  const YAML::Node& cdst = dst;
  if (cdst[key.Scalar()]) dst.remove(key.Scalar());
  dst[key] = value;
}

// yaml-cpp's node memory is not safe to mix across documents: a node's memory follows its handle's
// holder, and merging two holders redirects only one of them, so a node later added through a
// handle left behind lives in a memory the merged tree does not own. When that handle goes (an
// included file's tree at the end of its merge), those nodes are freed while the tree still
// points at them: a use-after-free, seen as a crash or as a value replaced by some other key
// (three levels, `include: dagger.yaml` + `eval_expert: {policy: {v_max: 90}}`). So every holder
// the composition makes (each parsed file, each fresh mapping) is kept until the spec is done
// with: ComposedSpec::keep_alive.
using KeepAlive = std::vector<YAML::Node>;

// A fresh mapping with `n`'s entries: merging into it must not change other aliases of `n`.
YAML::Node copy_map(const YAML::Node& n, KeepAlive& keep) {
  YAML::Node m(YAML::NodeType::Map);
  keep.push_back(m);
  for (auto it = n.begin(); it != n.end(); ++it) m[it->first] = it->second;
  return m;
}

// Merges `src` (the value for `key`, at `path`) into the mapping `dst`: mappings merge key by
// key, anything else replaces; null removes the key.
void merge_key(YAML::Node dst, Origin& dst_origin, const YAML::Node& key_node, const Tree& src, const std::string& path,
               KeepAlive& alive) {
  const std::string key = key_node.Scalar();
  const YAML::Node& cdst = dst;
  YAML::Node cur = cdst[key];
  if (src.node.IsNull() && cur) {
    dst.remove(key);
    erase_under(dst_origin, path);
    return;
  }
  if (cur && cur.IsMap() && src.node.IsMap()) {
    SourceLoc keep = dst_origin.count(path) ? dst_origin[path] : SourceLoc{};
    if (keep.line < 0 && cur.Mark().line >= 0) keep.line = cur.Mark().line + 1, keep.column = cur.Mark().column + 1;
    if (keep.file.empty()) {
      if (const SourceLoc* o = origin_of(dst_origin, path)) keep.file = o->file;
    }
    YAML::Node copy = copy_map(cur, alive);
    set_key(dst, key_node, copy);
    dst_origin[path] = keep;
    for (auto it = src.node.begin(); it != src.node.end(); ++it) {
      if (!it->first.IsScalar()) {
        copy[it->first] = it->second;  // validation reports the key
        continue;
      }
      const std::string k = it->first.Scalar();
      merge_key(copy, dst_origin, it->first, subtree(src, k, join(path, k)), join(path, k), alive);
    }
    return;
  }
  set_key(dst, key_node, src.node);
  erase_under(dst_origin, path);
  for (const auto& [p, l] : src.origin) dst_origin[p] = l;
}

class Composer {
 public:
  std::vector<SpecError> errors;
  std::uintmax_t bytes = 0;
  int files = 0;
  std::vector<fs::path> stack;      // canonical paths of the files being read: a cycle check
  std::vector<std::string> labels;  // the same files as named in messages
  std::vector<std::string> read;    // every file included, in reading order
  KeepAlive keep;                   // every node holder made while composing (see KeepAlive)

  // `n`, a value of file `label` at key path `kp`, with the includes in it and in the mappings
  // under it merged.
  Tree resolve(const YAML::Node& n, const std::string& label, const fs::path& dir, const std::string& kp) {
    Tree t;
    t.origin[kp] = at(label, n);
    t.node.reset(n);
    if (!n.IsMap()) return t;
    const YAML::Node inc = n["include"];
    if (!inc) {
      std::vector<std::pair<std::string, Tree>> changed;
      for (auto it = n.begin(); it != n.end(); ++it) {
        if (!it->first.IsScalar()) continue;  // validation reports it
        Tree c = resolve(it->second, label, dir, join(kp, it->first.Scalar()));
        if (c.changed) changed.emplace_back(it->first.Scalar(), std::move(c));
      }
      for (auto& [k, c] : changed) {  // in place: the mapping keeps its position
        t.node[k] = c.node;
        for (const auto& [p, l] : c.origin) t.origin[p] = l;
        t.changed = true;
      }
      return t;
    }
    t.node.reset(YAML::Node(YAML::NodeType::Map));  // rebinds: `=` would overwrite `n` itself
    keep.push_back(t.node);
    t.changed = true;
    const std::string ikp = join(kp, "include");
    std::vector<std::pair<YAML::Node, std::string>> entries;
    if (inc.IsScalar()) {
      entries.emplace_back(inc, ikp);
    } else if (inc.IsSequence()) {
      for (std::size_t i = 0; i < inc.size(); ++i) entries.emplace_back(inc[i], ikp + "[" + std::to_string(i) + "]");
    } else {
      errors.emplace_back(at(label, inc), ikp, "expected a spec file to include or a list of them, got a mapping");
    }
    for (const auto& [e, ekp] : entries) {
      if (!e.IsScalar() || e.Scalar().empty()) {
        errors.emplace_back(at(label, e), ekp, "expected the path of a spec file to include");
        continue;
      }
      Tree sub;
      if (!include_file(e, label, dir, kp, ekp, sub)) continue;
      for (auto it = sub.node.begin(); it != sub.node.end(); ++it) {
        if (!it->first.IsScalar()) {
          t.node[it->first] = it->second;  // validation reports the key
          continue;
        }
        const std::string k = it->first.Scalar();
        merge_key(t.node, t.origin, it->first, subtree(sub, k, join(kp, k)), join(kp, k), keep);
      }
    }
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!it->first.IsScalar()) {
        t.node[it->first] = it->second;
        continue;
      }
      const std::string k = it->first.Scalar();
      if (k == "include") continue;
      merge_key(t.node, t.origin, it->first, resolve(it->second, label, dir, join(kp, k)), join(kp, k), keep);
    }
    return t;
  }

 private:
  std::string chain(const std::string& last) const {
    std::string s;
    for (const auto& l : labels) s += l + " -> ";
    return s + last;
  }

  bool include_file(const YAML::Node& e, const std::string& label, const fs::path& dir, const std::string& kp,
                    const std::string& ekp, Tree& out) {
    fs::path p = e.Scalar();
    if (p.is_relative()) p = dir / p;
    const std::string inc_label = p.lexically_normal().string();
    auto fail = [&](const std::string& msg) {
      errors.emplace_back(at(label, e), ekp, "cannot include '" + printable(e.Scalar()) + "': " + msg);
      return false;
    };
    std::error_code ec;
    fs::path canon = fs::weakly_canonical(p, ec);
    if (ec) canon = fs::absolute(p, ec).lexically_normal();
    if (std::find(stack.begin(), stack.end(), canon) != stack.end()) return fail("include cycle: " + chain(inc_label));
    if (static_cast<int>(stack.size()) > kMaxIncludeDepth)
      return fail("includes nest deeper than " + std::to_string(kMaxIncludeDepth) + " files: " + chain(inc_label));
    if (++files > kMaxIncludeFiles)
      return fail("a spec may include at most " + std::to_string(kMaxIncludeFiles) + " files in all");
    if (bytes >= kMaxSpecBytes) return fail("the spec and its includes exceed 16 MiB together");
    std::string text;
    try {
      text = read_file(p, kMaxSpecBytes - bytes);
    } catch (const std::exception& x) {
      return fail(x.what());
    }
    bytes += text.size();
    read.push_back(inc_label);
    YAML::Node root;
    try {
      root = parse_yaml(text, inc_label);
    } catch (const SpecErrors& x) {
      errors.insert(errors.end(), x.errors().begin(), x.errors().end());
      return false;
    }
    std::size_t before = errors.size();
    check_duplicate_keys(root, inc_label, errors);
    if (errors.size() != before) return false;
    if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    keep.push_back(root);
    if (!root.IsMap()) {
      errors.emplace_back(SourceLoc{inc_label, 1, 1}, ekp,
                          "an included spec file must hold a mapping (it is merged into '" +
                              (kp.empty() ? std::string("the spec") : kp) + "')");
      return false;
    }
    stack.push_back(canon);
    labels.push_back(inc_label);
    Tree r = resolve(root, inc_label, p.parent_path(), kp);
    out.node.reset(r.node);
    out.origin = std::move(r.origin);
    stack.pop_back();
    labels.pop_back();
    return true;
  }
};

}  // namespace

const SourceLoc* origin_of(const std::map<std::string, SourceLoc>& origin, const std::string& key_path, bool* exact) {
  if (exact) *exact = true;
  for (std::string p = key_path;;) {
    if (auto it = origin.find(p); it != origin.end()) return &it->second;
    if (exact) *exact = false;
    if (p.empty()) return nullptr;
    auto cut = p.find_last_of(".[");
    p = cut == std::string::npos ? std::string() : p.substr(0, cut);
  }
}

ComposedSpec compose_spec(const std::string& text, const std::string& label, const fs::path& dir) {
  YAML::Node root = parse_yaml(text, label);
  std::vector<SpecError> errors;
  check_duplicate_keys(root, label, errors);
  if (!errors.empty()) throw SpecErrors(std::move(errors));
  Composer c;
  c.keep.push_back(root);
  c.bytes = text.size();
  std::error_code ec;
  fs::path self = fs::weakly_canonical(label, ec);
  c.stack.push_back(ec ? fs::path(label) : self);
  c.labels.push_back(label);
  Tree t = c.resolve(root, label, dir, "");
  if (t.changed) check_duplicate_keys(t.node, label, c.errors);  // the merged tree's size
  if (!c.errors.empty()) throw SpecErrors(std::move(c.errors));
  return ComposedSpec{t.node, std::move(t.origin), std::move(c.read), std::move(c.keep)};
}

}  // namespace il::detail
