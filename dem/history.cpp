#include "dem/history.hpp"

#include <algorithm>
#include <stdexcept>

#include "dem/material.hpp"
#include "dem/terms/registry.hpp"

namespace dem {

namespace {

[[noreturn]] void fail(const std::string& m) { throw std::invalid_argument(m); }

std::string term_name(const terms::TermDecl* t) {
  return t ? std::string(t->slot) + ":" + t->model : std::string("no term");
}

// -1 x a Vec3 or float slot in place (the multiplication the springs have always been flipped with)
void negate(std::byte* p, HistoryType t) {
  if (t == HistoryType::Vec3) {
    double d[3];
    std::memcpy(d, p, sizeof d);
    for (double& x : d) x = -1.0 * x;
    std::memcpy(p, d, sizeof d);
  } else if (t == HistoryType::Float) {
    float f;
    std::memcpy(&f, p, sizeof f);
    f = -1.0f * f;
    std::memcpy(p, &f, sizeof f);
  }
}

}  // namespace

const char* to_string(HistoryType t) {
  switch (t) {
    case HistoryType::Vec3: return "Vec3";
    case HistoryType::Float: return "float";
    case HistoryType::Byte: return "byte";
  }
  return "?";
}

const HistorySlotDecl* find_history_slot(std::string_view name, const terms::TermDecl** term) {
  for (const terms::TermDecl& t : terms::registry())
    for (const HistorySlotDecl& s : t.history)
      if (name == s.name) {
        if (term) *term = &t;
        return &s;
      }
  if (term) *term = nullptr;
  return nullptr;
}

HistoryLayout::HistoryLayout() { offsets_.at.fill(-1); }

void HistoryLayout::finish() {
  offsets_.at.fill(-1);
  for (const Slot& s : slots_)
    if (s.decl && s.decl->type == s.type) offsets_.at[static_cast<std::size_t>(s.decl->key)] = static_cast<std::int32_t>(s.offset);
}

HistoryLayout HistoryLayout::of(const std::vector<const HistorySlotDecl*>& decls) {
  HistoryLayout L;
  std::size_t off = 0;
  for (HistoryType t : {HistoryType::Vec3, HistoryType::Float, HistoryType::Byte})
    for (const HistorySlotDecl* d : decls) {
      if (d->type != t) continue;
      for (const Slot& s : L.slots_)
        if (s.decl->key == d->key || s.name == d->name)
          throw std::logic_error(std::string("history slot '") + d->name + "' declared twice");
      const terms::TermDecl* term = nullptr;
      find_history_slot(d->name, &term);
      L.slots_.push_back({d->name, t, static_cast<std::uint32_t>(off), d, term});
      off += history_size(t);
    }
  L.stride_ = (off + 7) / 8 * 8;
  L.finish();
  return L;
}

HistoryLayout HistoryLayout::for_laws(const MaterialTable& m, bool warm_starts) {
  std::vector<std::string> act;
  for (int a = 0; a < m.size(); ++a)
    for (int b = 0; b < m.size(); ++b)
      for (std::string& t : terms::active_terms(m.law(a, b)))
        if (std::find(act.begin(), act.end(), t) == act.end()) act.push_back(std::move(t));
  std::vector<const HistorySlotDecl*> slots;
  for (const terms::TermDecl& t : terms::registry()) {
    if (std::find(act.begin(), act.end(), std::string(t.slot) + ":" + t.model) == act.end()) continue;
    for (const HistorySlotDecl& s : t.history)
      if (warm_starts || !s.warm_start) slots.push_back(&s);
  }
  return of(slots);
}

HistoryLayout HistoryLayout::described(const std::vector<Slot>& slots, std::size_t stride) {
  if (stride % 8 != 0) fail("history record stride " + std::to_string(stride) + " is not a multiple of 8 bytes");
  HistoryLayout L;
  for (const Slot& s : slots) {
    if (s.type != HistoryType::Vec3 && s.type != HistoryType::Float && s.type != HistoryType::Byte)
      fail("history slot '" + s.name + "' has an unknown type");
    const std::size_t size = history_size(s.type);
    const std::size_t align = s.type == HistoryType::Byte ? 1 : s.type == HistoryType::Float ? 4 : 8;
    if (s.offset % align != 0 || s.offset + size > stride)
      fail("history slot '" + s.name + "' lies outside its record or is misaligned");
    for (const Slot& o : L.slots_) {
      if (o.name == s.name) fail("history slot '" + s.name + "' appears twice");
      if (s.offset < o.offset + history_size(o.type) && o.offset < s.offset + size)
        fail("history slots '" + o.name + "' and '" + s.name + "' overlap");
    }
    Slot t = s;
    t.decl = find_history_slot(s.name, &t.term);
    L.slots_.push_back(std::move(t));
  }
  L.stride_ = stride;
  L.finish();
  return L;
}

const HistoryLayout::Slot* HistoryLayout::find(std::string_view name) const {
  for (const Slot& s : slots_)
    if (s.name == name) return &s;
  return nullptr;
}

std::string HistoryLayout::describe() const {
  std::string out;
  for (const Slot& s : slots_)
    out += (out.empty() ? "" : ", ") + s.name + " (" + to_string(s.type) + " at " + std::to_string(s.offset) + ")";
  return (out.empty() ? std::string("no slots") : out) + "; stride " + std::to_string(stride_);
}

bool HistoryLayout::operator==(const HistoryLayout& o) const {
  if (stride_ != o.stride_ || slots_.size() != o.slots_.size()) return false;
  for (std::size_t k = 0; k < slots_.size(); ++k)
    if (slots_[k].name != o.slots_[k].name || slots_[k].type != o.slots_[k].type || slots_[k].offset != o.slots_[k].offset)
      return false;
  return true;
}

bool HistoryLayout::empty(const std::byte* r) const {
  for (const Slot& s : slots_) {
    const std::byte* p = r + s.offset;
    switch (s.type) {
      case HistoryType::Vec3: {
        Vec3 v;
        std::memcpy(static_cast<void*>(&v), p, sizeof v);
        if (v.squaredNorm() > 0) return false;
        break;
      }
      case HistoryType::Float: {
        float f;
        std::memcpy(&f, p, sizeof f);
        if (f != 0) return false;
        break;
      }
      case HistoryType::Byte:
        if (*p != std::byte{0}) return false;
        break;
    }
  }
  return true;
}

void HistoryLayout::copy(const std::byte* from, std::byte* to, bool flip) const {
  if (stride_) std::memcpy(to, from, stride_);
  if (flip)
    for (const Slot& s : slots_)
      if (s.decl && s.decl->negate_on_swap) negate(to + s.offset, s.type);
}

HistoryMap::HistoryMap(const HistoryLayout& from, const HistoryLayout& to) : to_stride_(to.stride()) {
  identity_ = from == to;
  for (const HistoryLayout::Slot& s : from.slots()) {
    if (!s.decl) fail("contact history slot '" + s.name + "' (" + to_string(s.type) + ") is declared by no term of this build");
    if (s.decl->type != s.type)
      fail("contact history slot '" + s.name + "' holds a " + to_string(s.type) + ", term " + term_name(s.term) +
           " declares a " + to_string(s.decl->type));
    const HistoryLayout::Slot* t = to.find(s.name);
    if (!t) continue;   // its term cannot act here: dropped
    parts_.push_back({s.offset, t->offset, s.type, s.decl->negate_on_swap});
  }
}

void HistoryMap::copy(const std::byte* from, std::byte* to, bool flip) const {
  if (identity_) {
    if (to_stride_) std::memcpy(to, from, to_stride_);
  } else {
    if (to_stride_) std::memset(to, 0, to_stride_);
    for (const Part& p : parts_) std::memcpy(to + p.to, from + p.from, history_size(p.type));
  }
  if (flip)
    for (const Part& p : parts_)
      if (p.negate_on_swap) negate(to + p.to, p.type);
}

void HistoryStore::assign(std::size_t n) {
  words_.assign(n * words(), Word{});
  n_ = n;
}

std::byte* HistoryStore::append() {
  words_.resize(words_.size() + words(), Word{});
  ++n_;
  return (*this)[n_ - 1];
}

void HistoryStore::append(const std::byte* rec) {
  std::byte* r = append();
  if (stride()) std::memcpy(r, rec, stride());
}

void HistoryStore::resize(std::size_t n) {
  words_.resize(n * words(), Word{});
  n_ = n;
}

}  // namespace dem
