#pragma once
// The generic per-contact history (issue #22, "terms own their parameters"; DESIGN.md §4).
//
// A term that keeps state from step to step declares its slots in its TermDecl
// (dem/terms/param_spec.hpp): a HistorySlotDecl each, with its key, name, type, unit and meaning.
// A HistoryLayout is built from the slots of the terms that can act in a simulation (those some
// resolved law of the material table switches on, terms::active_terms); it gives each slot an
// offset and the record its stride. One flat HistoryStore per list (the pairs of the neighbour
// list, each wall's list, the tool's contacts) holds one record per contact.
//
// The kernel reads a contact's record through a ContactHistory view: the record's address and the
// layout's offsets by key (loaded once per loop). A term asks the view for its slot by key and gets
// a null pointer where the slot is not in the layout (no term that uses it can act): it pays
// nothing. Everything else (neighbour-rebuild carry-over, wall lists, save / restore, the tool,
// checkpoints) moves whole records: copy one (negating the slots seen from a pair's first
// particle when the pair's order flips), zero one, ask whether one is empty, or map one layout
// onto another by slot name (HistoryMap), never naming a slot.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "dem/types.hpp"

namespace dem {

namespace terms {
struct TermDecl;
}
class MaterialTable;

// What a slot holds.
enum class HistoryType : std::uint8_t { Vec3 = 1, Float = 2, Byte = 3 };

constexpr std::size_t history_size(HistoryType t) {
  return t == HistoryType::Vec3 ? sizeof(Vec3) : t == HistoryType::Float ? sizeof(float) : 1;
}
const char* to_string(HistoryType t);

template <class T> inline constexpr HistoryType history_type = HistoryType::Byte;
template <> inline constexpr HistoryType history_type<Vec3> = HistoryType::Vec3;
template <> inline constexpr HistoryType history_type<float> = HistoryType::Float;

// The key of each slot: the kernel's index into the layout's offsets (no lookup by name in the
// loop). One enumerator per declared slot; the slot itself (name, type, meaning) is declared by
// the term that keeps it, and tests/dem/test_history.cpp holds every key to one declaration.
enum class HistoryKey : std::uint8_t {
  shear,   // tangential:mindlin
  roll,    // rolling:elastic_plastic
  flags,   // cohesion:jkr
  jkr_s,   // cohesion:jkr (warm start)
  count
};
inline constexpr std::size_t kHistoryKeys = static_cast<std::size_t>(HistoryKey::count);

// One history slot as a term declares it.
struct HistorySlotDecl {
  HistoryKey key;
  const char* name;        // the name in state files ("shear")
  HistoryType type;
  const char* unit;        // "-" for none
  const char* meaning;
  // A pair's value is seen from its first particle (a spring displacement, a torque): negated
  // when the pair's order flips (neighbour rebuild, save by particle id).
  bool negate_on_swap = false;
  // Only the start of a solve, no state: the stores of the wall and tool contacts go without it
  // (they solve from scratch, as they always have), and a state file without it loads as zeros.
  bool warm_start = false;
  // A state file with a negative value in this slot is refused.
  bool nonnegative = false;
};

// The offsets of the slots in a record, by key; -1: not in the layout.
struct HistoryOffsets {
  std::array<std::int32_t, kHistoryKeys> at;
};

// One contact's history as the kernel sees it: its record and the layout's offsets.
struct ContactHistory {
  std::byte* rec = nullptr;
  HistoryOffsets off;
  // The slot of key k, or null where the layout has none.
  template <class T>
  T* get(HistoryKey k) const {
    const std::int32_t o = off.at[static_cast<std::size_t>(k)];
    return o < 0 ? nullptr : reinterpret_cast<T*>(rec + o);
  }
};

// Where each slot of a record lies.
class HistoryLayout {
 public:
  struct Slot {
    std::string name;
    HistoryType type;
    std::uint32_t offset;
    const HistorySlotDecl* decl;     // this build's declaration of the name (null: none declares it)
    const terms::TermDecl* term;     // the term declaring it (null likewise)
  };

  HistoryLayout();   // no slots, stride 0
  // The slots of the terms that some law of the table switches on (warm starts only if asked).
  static HistoryLayout for_laws(const MaterialTable& m, bool warm_starts);
  // The given declarations, Vec3 slots first, then floats, then bytes (each in the given order);
  // the stride is rounded up to 8 bytes.
  static HistoryLayout of(const std::vector<const HistorySlotDecl*>& slots);
  // A layout described by names, types and offsets (a state file's); the names are matched to
  // this build's declarations. Throws std::invalid_argument when a slot overlaps another, lies
  // outside the stride or is misaligned, a name repeats, or the stride is not a multiple of 8.
  static HistoryLayout described(const std::vector<Slot>& slots, std::size_t stride);

  std::size_t stride() const { return stride_; }
  const std::vector<Slot>& slots() const { return slots_; }
  const Slot* find(std::string_view name) const;
  const HistoryOffsets& offsets() const { return offsets_; }
  // "shear (Vec3 at 0), flags (Byte at 24); stride 32"
  std::string describe() const;
  bool operator==(const HistoryLayout& o) const;

  // Record operations, for any layout.
  void zero(std::byte* r) const {
    if (stride_) std::memset(r, 0, stride_);
  }
  // Every slot zero (a Vec3 by its squared norm, as the springs have always been tested).
  bool empty(const std::byte* r) const;
  // Copies a record of this layout; flip negates the negate_on_swap slots.
  void copy(const std::byte* from, std::byte* to, bool flip) const;

 private:
  void finish();
  std::vector<Slot> slots_;
  std::size_t stride_ = 0;
  HistoryOffsets offsets_;
};

// The declaration of a slot name by any term of the registry, with its term (null: none).
const HistorySlotDecl* find_history_slot(std::string_view name, const terms::TermDecl** term = nullptr);

// Records of one layout written into another by slot name. A slot the target has and the source
// lacks is zero (a term the source's simulation did not use starts fresh, as it always has); a
// slot the source has and the target lacks is dropped (its term cannot act in the target).
// Refused (std::invalid_argument naming the slot): a source slot no term of this build declares,
// or one whose type differs from the declaration.
class HistoryMap {
 public:
  HistoryMap(const HistoryLayout& from, const HistoryLayout& to);
  void copy(const std::byte* from, std::byte* to, bool flip) const;
  bool identity() const { return identity_; }

 private:
  struct Part {
    std::uint32_t from, to;
    HistoryType type;
    bool negate_on_swap;
  };
  std::vector<Part> parts_;
  std::size_t to_stride_ = 0;
  bool identity_ = false;
};

// One record per contact, flat, in the layout's stride (8-byte aligned storage).
class HistoryStore {
 public:
  HistoryStore() = default;
  explicit HistoryStore(HistoryLayout layout) : layout_(std::move(layout)) {}
  const HistoryLayout& layout() const { return layout_; }
  std::size_t stride() const { return layout_.stride(); }
  std::size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }

  std::byte* data() { return reinterpret_cast<std::byte*>(words_.data()); }
  const std::byte* data() const { return reinterpret_cast<const std::byte*>(words_.data()); }
  std::byte* operator[](std::size_t k) { return data() + k * stride(); }
  const std::byte* operator[](std::size_t k) const { return data() + k * stride(); }

  void assign(std::size_t n);   // n zero records
  void zero_all() {
    if (!words_.empty()) std::memset(data(), 0, words_.size() * sizeof(Word));
  }
  void clear() {
    words_.clear();
    n_ = 0;
  }
  void reserve(std::size_t n) { words_.reserve(n * words()); }
  void swap(HistoryStore& o) noexcept {
    std::swap(layout_, o.layout_);
    words_.swap(o.words_);
    std::swap(n_, o.n_);
  }
  std::byte* append();                    // a zero record at the end
  void append(const std::byte* rec);      // a copy of a record of this layout (not of this store)
  void resize(std::size_t n);             // new records zero
  // The value of a slot of record k by name (tests, reports); zero where the layout lacks it.
  template <class T>
  T value(std::size_t k, std::string_view slot) const {
    const HistoryLayout::Slot* s = layout_.find(slot);
    if (!s || s->type != history_type<T>) {
      if constexpr (std::is_same_v<T, Vec3>) return Vec3::Zero();
      else return T(0);
    }
    T v;
    std::memcpy(static_cast<void*>(&v), (*this)[k] + s->offset, sizeof(T));
    return v;
  }

 private:
  // 8-byte aligned raw storage: the kernel's typed accesses and the byte-wise record operations
  // (memcpy / memset) are the only ones
  struct alignas(8) Word {
    std::byte b[8];
  };
  std::size_t words() const { return stride() / 8; }
  HistoryLayout layout_;
  std::vector<Word> words_;
  std::size_t n_ = 0;
};

// Contacts by particle id with their records: what Simulation::save_contacts() gives,
// restore_contacts() takes and a state file holds. The records' layout names their slots, so
// contacts saved under one layout are restored under another (HistoryMap's rules).
struct SavedContacts {
  struct Ids {
    Id a, b;   // a < b for pairs (the record seen from a); b = -1 - wall index for wall contacts
  };
  std::vector<Ids> ids;
  HistoryStore records;   // records[k] is the history of ids[k]
  std::size_t size() const { return ids.size(); }
  // Keeps the contacts whose ids pass keep(ids), in order.
  template <class F>
  void keep_if(F keep) {
    std::size_t n = 0;
    const std::size_t st = records.stride();
    for (std::size_t k = 0; k < ids.size(); ++k)
      if (keep(ids[k])) {
        if (n != k) {
          ids[n] = ids[k];
          if (st) std::memcpy(records[n], records[k], st);
        }
        ++n;
      }
    ids.resize(n);
    records.resize(n);
  }
};

}  // namespace dem
