// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/replay/message_definition.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <utility>

namespace cbf_teleop {
namespace wrapper {
namespace {

struct Builtin {
  const char* name;
  FieldType type;
};
constexpr Builtin kBuiltins[] = {
    {"bool", FieldType::kBool},       {"int8", FieldType::kInt8},
    {"byte", FieldType::kInt8},       {"uint8", FieldType::kUint8},
    {"char", FieldType::kUint8},      {"int16", FieldType::kInt16},
    {"uint16", FieldType::kUint16},   {"int32", FieldType::kInt32},
    {"uint32", FieldType::kUint32},   {"int64", FieldType::kInt64},
    {"uint64", FieldType::kUint64},   {"float32", FieldType::kFloat32},
    {"float64", FieldType::kFloat64}, {"string", FieldType::kString},
    {"time", FieldType::kTime},       {"duration", FieldType::kDuration},
};

/// Bytes of a built-in type on the wire; 0 for string (a u32 length, then the bytes) and kMessage.
std::size_t wireSize(FieldType type) {
  switch (type) {
    case FieldType::kBool:
    case FieldType::kInt8:
    case FieldType::kUint8:
      return 1;
    case FieldType::kInt16:
    case FieldType::kUint16:
      return 2;
    case FieldType::kInt32:
    case FieldType::kUint32:
    case FieldType::kFloat32:
      return 4;
    case FieldType::kInt64:
    case FieldType::kUint64:
    case FieldType::kFloat64:
    case FieldType::kTime:
    case FieldType::kDuration:
      return 8;
    case FieldType::kString:
    case FieldType::kMessage:
      return 0;
  }
  return 0;
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v'; }

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && isSpace(s[b])) ++b;
  while (e > b && isSpace(s[e - 1])) --e;
  return s.substr(b, e - b);
}

/// A line of three or more '=' only: the separator before each used type's definition.
bool isSeparator(const std::string& line) {
  if (line.size() < 3) return false;
  for (char c : line) {
    if (c != '=') return false;
  }
  return true;
}

/// Sizes beyond this are refused as corrupt (no message of a bag is that large) [bytes].
constexpr std::size_t kMaxMessageSize = std::size_t{1} << 40;

/// `a · b`, or kMaxMessageSize + 1 when it exceeds kMaxMessageSize.
std::size_t boundedProduct(std::size_t a, std::size_t b) {
  if (a != 0 && b > kMaxMessageSize / a) return kMaxMessageSize + 1;
  return a * b;
}

}  // namespace

const char* toString(FieldType type) {
  switch (type) {
    case FieldType::kMessage:
      return "message";
    default:
      break;
  }
  for (const Builtin& b : kBuiltins) {
    if (b.type == type && std::strcmp(b.name, "byte") != 0 && std::strcmp(b.name, "char") != 0) {
      return b.name;
    }
  }
  return "unknown";
}

bool MessageDefinition::parse(const std::string& datatype, const std::string& text,
                              std::string* why) {
  types_.clear();
  auto fail = [this, why](const std::string& message) {
    types_.clear();
    *why = message;
    return false;
  };
  // Pass 1: the sections, their fields, the names of the nested types they use.
  std::vector<std::vector<std::string>> used;  // per type, per field: the nested type's name
  types_.push_back(Type{datatype, {}, true, 0, 0});
  used.emplace_back();
  bool expect_name = false;  // after a separator: "MSG: package/Type"
  long line_number = 0;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    std::string line = trim(text.substr(begin, end - begin));
    begin = end + 1;
    ++line_number;
    const std::string where = "line " + std::to_string(line_number);
    if (isSeparator(line)) {
      expect_name = true;
      continue;
    }
    if (expect_name) {
      if (line.empty()) continue;
      if (line.compare(0, 4, "MSG:") != 0) {
        return fail(where + ": a type's definition must start with 'MSG: package/Type'");
      }
      const std::string name = trim(line.substr(4));
      if (name.empty()) return fail(where + ": 'MSG:' without a type name");
      for (const Type& t : types_) {
        if (t.name == name) return fail(where + ": type " + name + " is defined twice");
      }
      if (types_.size() >= kMaxTypes) return fail("more than the types a definition may have");
      types_.push_back(Type{name, {}, true, 0, 0});
      used.emplace_back();
      expect_name = false;
      continue;
    }
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line = trim(line.substr(0, hash));
    if (line.empty()) continue;
    if (line.find('=') != std::string::npos) continue;  // a constant: not serialised
    std::size_t split = 0;
    while (split < line.size() && !isSpace(line[split])) ++split;
    const std::string type_token = line.substr(0, split);
    const std::string name = trim(line.substr(split));
    if (name.empty()) return fail(where + ": '" + line + "' is not 'type name'");
    for (char c : name) {
      if (isSpace(c)) return fail(where + ": '" + line + "' is not 'type name'");
    }
    Type& type = types_.back();
    if (type.fields.size() >= kMaxFieldsPerType) {
      return fail(where + ": more fields than a type may have");
    }
    for (const Field& f : type.fields) {
      if (f.name == name) return fail(where + ": field " + name + " twice in " + type.name);
    }
    Field field;
    field.name = name;
    std::string base = type_token;
    const std::size_t bracket = type_token.find('[');
    if (bracket != std::string::npos) {
      base = type_token.substr(0, bracket);
      const std::string length = type_token.substr(bracket + 1);
      if (length.empty() || length.back() != ']') {
        return fail(where + ": bad array type '" + type_token + "'");
      }
      const std::string digits = length.substr(0, length.size() - 1);
      if (digits.empty()) {
        field.array = kVariableArray;
      } else {
        long n = 0;
        for (char c : digits) {
          if (c < '0' || c > '9' || n > kMaxFixedArray) {
            return fail(where + ": bad array length in '" + type_token + "'");
          }
          n = 10 * n + (c - '0');
        }
        if (n > kMaxFixedArray) return fail(where + ": array '" + type_token + "' is too long");
        field.array = n;
      }
    }
    std::string nested;
    bool builtin = false;
    for (const Builtin& b : kBuiltins) {
      if (base == b.name) {
        field.type = b.type;
        builtin = true;
      }
    }
    if (!builtin) {
      if (base.empty()) return fail(where + ": no type in '" + line + "'");
      field.type = FieldType::kMessage;
      if (base == "Header") {
        nested = "std_msgs/Header";
      } else if (base.find('/') != std::string::npos) {
        nested = base;
      } else {
        const std::size_t slash = type.name.find('/');
        nested = slash == std::string::npos ? base : type.name.substr(0, slash + 1) + base;
      }
    }
    type.fields.push_back(field);
    used.back().push_back(nested);
  }
  if (expect_name) return fail("the definition ends after a separator without 'MSG:'");
  // Pass 2: nested type names to indices, then sizes (which also finds cycles).
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < types_.size(); ++i) index[types_[i].name] = static_cast<int>(i);
  for (std::size_t t = 0; t < types_.size(); ++t) {
    for (std::size_t f = 0; f < types_[t].fields.size(); ++f) {
      Field& field = types_[t].fields[f];
      if (field.type != FieldType::kMessage) continue;
      const auto it = index.find(used[t][f]);
      if (it == index.end()) {
        return fail("type " + used[t][f] + " (field " + field.name + " of " + types_[t].name +
                    ") is not defined");
      }
      field.message = it->second;
    }
  }
  return resolveSizes(why) || fail(*why);
}

bool MessageDefinition::resolveSizes(std::string* why) {
  // Depth-first over the types, each finished before any type that contains it; a type met
  // again while it is being sized contains itself.
  enum State : std::uint8_t { kNew, kSizing, kSized };
  std::vector<State> state(types_.size(), kNew);
  struct Frame {
    int type;
    std::size_t next_field;
  };
  std::vector<Frame> stack;
  for (std::size_t root = 0; root < types_.size(); ++root) {
    if (state[root] != kNew) continue;
    stack.push_back(Frame{static_cast<int>(root), 0});
    state[root] = kSizing;
    while (!stack.empty()) {
      Frame& frame = stack.back();
      Type& type = types_[frame.type];
      if (frame.next_field < type.fields.size()) {
        const Field& field = type.fields[frame.next_field];
        if (field.type == FieldType::kMessage && state[field.message] != kSized) {
          if (state[field.message] == kSizing) {
            *why = "type " + types_[field.message].name + " contains itself";
            return false;
          }
          state[field.message] = kSizing;
          stack.push_back(Frame{field.message, 0});
          continue;
        }
        ++frame.next_field;
        continue;
      }
      // Every nested type is sized: size this one.
      bool fixed = true;
      std::size_t size = 0, min_size = 0;
      for (const Field& field : type.fields) {
        bool element_fixed = true;
        std::size_t element_size = wireSize(field.type), element_min = element_size;
        if (field.type == FieldType::kString) {
          element_fixed = false;
          element_min = 4;
        } else if (field.type == FieldType::kMessage) {
          const Type& nested = types_[field.message];
          element_fixed = nested.fixed_size;
          element_size = nested.size;
          element_min = nested.min_size;
        }
        if (field.array == kScalar) {
          fixed = fixed && element_fixed;
          size += element_size;
          min_size += element_min;
        } else if (field.array == kVariableArray) {
          fixed = false;
          min_size += 4;
        } else {
          const std::size_t n = static_cast<std::size_t>(field.array);
          fixed = fixed && element_fixed;
          size += boundedProduct(n, element_size);
          min_size += boundedProduct(n, element_min);
        }
        if (size > kMaxMessageSize || min_size > kMaxMessageSize) {
          *why = "type " + type.name + " is larger than any message can be";
          return false;
        }
      }
      type.fixed_size = fixed;
      type.size = fixed ? size : 0;
      type.min_size = min_size;
      state[frame.type] = kSized;
      stack.pop_back();
    }
  }
  return true;
}

const MessageDefinition::Field* MessageDefinition::find(const std::string& path) const {
  if (types_.empty()) return nullptr;
  int type = 0;
  std::size_t begin = 0;
  while (true) {
    const std::size_t dot = path.find('.', begin);
    const std::string name = path.substr(begin, dot == std::string::npos ? dot : dot - begin);
    const Field* found = nullptr;
    for (const Field& f : types_[type].fields) {
      if (f.name == name) found = &f;
    }
    if (found == nullptr || found->array != kScalar) return nullptr;
    if (dot == std::string::npos) return found;
    if (found->type != FieldType::kMessage) return nullptr;
    type = found->message;
    begin = dot + 1;
  }
}

// ---------------------------------------------------------------------------------------------
// FieldReader
// ---------------------------------------------------------------------------------------------

/// The bytes of one message and how far the walk has read them.
class FieldReader::Cursor {
 public:
  Cursor(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::size_t left() const { return size_ - pos_; }
  /// Advances by n bytes; false (and stays) when fewer are left.
  bool skip(std::size_t n) {
    if (n > left()) return false;
    pos_ += n;
    return true;
  }
  /// n ≤ 8 bytes, little endian, into an unsigned integer.
  bool little(std::size_t n, std::uint64_t* out) {
    if (n > left()) return false;
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(data_[pos_ + i]) << (8 * i);
    pos_ += n;
    *out = v;
    return true;
  }
  bool u32(std::uint32_t* out) {
    std::uint64_t v = 0;
    if (!little(4, &v)) return false;
    *out = static_cast<std::uint32_t>(v);
    return true;
  }
  bool bytes(std::size_t n, std::string* out) {
    if (n > left()) return false;
    out->assign(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return true;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

FieldReader::FieldReader(MessageDefinition definition, const std::vector<std::string>& paths)
    : definition_(std::move(definition)), slots_(paths.size()) {
  const std::vector<MessageDefinition::Type>& types = definition_.types();
  if (types.empty()) return;
  auto sized = [&types](Plan* plan, int type) {
    plan->type = type;
    plan->slot.assign(types[type].fields.size(), -1);
    plan->child.assign(types[type].fields.size(), -1);
  };
  sized(&plan_, 0);
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const MessageDefinition::Field* leaf = definition_.find(paths[i]);
    if (leaf == nullptr || leaf->type == FieldType::kMessage) continue;
    // find() said the path exists: walk it again, making the plans on the way.
    Plan* plan = &plan_;
    std::size_t begin = 0;
    while (true) {
      const std::size_t dot = paths[i].find('.', begin);
      const std::string name = paths[i].substr(begin, dot == std::string::npos ? dot : dot - begin);
      const std::vector<MessageDefinition::Field>& fields = types[plan->type].fields;
      std::size_t f = 0;
      while (fields[f].name != name) ++f;
      if (dot == std::string::npos) {
        if (plan->slot[f] < 0) {
          plan->slot[f] = static_cast<int>(i);
          slots_[i].type = static_cast<int>(leaf->type);
        }
        break;
      }
      if (plan->child[f] < 0) {
        plan->child[f] = static_cast<int>(plan->children.size());
        plan->children.emplace_back();
        sized(&plan->children.back(), fields[f].message);
      }
      plan = &plan->children[plan->child[f]];
      begin = dot + 1;
    }
  }
}

bool FieldReader::read(const std::uint8_t* data, std::size_t size, std::string* why) {
  if (definition_.types().empty()) {
    *why = "no definition";
    return false;
  }
  Cursor cursor(data, size);
  if (!walk(plan_, &cursor)) {
    *why = "the message ends before its last field (or a length runs past its end)";
    return false;
  }
  if (cursor.left() != 0) {
    *why = std::to_string(cursor.left()) + " byte(s) after the last field of the definition";
    return false;
  }
  return true;
}

bool FieldReader::walk(const Plan& plan, Cursor* cursor) {
  const std::vector<MessageDefinition::Field>& fields = definition_.types()[plan.type].fields;
  for (std::size_t f = 0; f < fields.size(); ++f) {
    if (plan.slot[f] >= 0) {
      if (!capture(fields[f], &slots_[plan.slot[f]], cursor)) return false;
    } else if (plan.child[f] >= 0) {
      if (!walk(plan.children[plan.child[f]], cursor)) return false;
    } else if (!skipField(fields[f], cursor)) {
      return false;
    }
  }
  return true;
}

bool FieldReader::skipField(const MessageDefinition::Field& field, Cursor* cursor) const {
  if (field.array == MessageDefinition::kScalar) {
    return skipValue(field.type, field.message, cursor);
  }
  std::uint32_t count = 0;
  if (field.array == MessageDefinition::kVariableArray) {
    if (!cursor->u32(&count)) return false;
  } else {
    count = static_cast<std::uint32_t>(field.array);
  }
  bool fixed = field.type != FieldType::kString;
  std::size_t size = wireSize(field.type), min_size = field.type == FieldType::kString ? 4 : size;
  if (field.type == FieldType::kMessage) {
    const MessageDefinition::Type& nested = definition_.types()[field.message];
    fixed = nested.fixed_size;
    size = nested.size;
    min_size = nested.min_size;
  }
  if (fixed) {
    if (size != 0 && count > cursor->left() / size) return false;
    return cursor->skip(static_cast<std::size_t>(count) * size);
  }
  // Elements of variable size take at least 4 bytes each: the count is bounded by the bytes.
  if (count > cursor->left() / min_size) return false;
  for (std::uint32_t i = 0; i < count; ++i) {
    if (!skipValue(field.type, field.message, cursor)) return false;
  }
  return true;
}

bool FieldReader::skipValue(FieldType type, int message, Cursor* cursor) const {
  if (type == FieldType::kString) {
    std::uint32_t length = 0;
    return cursor->u32(&length) && cursor->skip(length);
  }
  if (type != FieldType::kMessage) return cursor->skip(wireSize(type));
  const MessageDefinition::Type& nested = definition_.types()[message];
  if (nested.fixed_size) return cursor->skip(nested.size);
  for (const MessageDefinition::Field& f : nested.fields) {
    if (!skipField(f, cursor)) return false;
  }
  return true;
}

bool FieldReader::capture(const MessageDefinition::Field& field, Slot* slot, Cursor* cursor) {
  std::uint64_t raw = 0;
  switch (field.type) {
    case FieldType::kString: {
      std::uint32_t length = 0;
      return cursor->u32(&length) && cursor->bytes(length, &slot->text);
    }
    case FieldType::kTime:
    case FieldType::kDuration:
      return cursor->u32(&slot->sec) && cursor->u32(&slot->nsec);
    case FieldType::kFloat32: {
      if (!cursor->little(4, &raw)) return false;
      float f = 0.0f;
      const std::uint32_t bits = static_cast<std::uint32_t>(raw);
      std::memcpy(&f, &bits, sizeof(f));
      slot->is_float = true;
      slot->real = f;
      return true;
    }
    case FieldType::kFloat64: {
      if (!cursor->little(8, &raw)) return false;
      slot->is_float = true;
      std::memcpy(&slot->real, &raw, sizeof(slot->real));
      return true;
    }
    case FieldType::kBool:
    case FieldType::kUint8:
    case FieldType::kUint16:
    case FieldType::kUint32:
    case FieldType::kUint64:
      if (!cursor->little(wireSize(field.type), &raw)) return false;
      slot->unsigned_ = raw;
      slot->integer = raw > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())
                          ? std::numeric_limits<std::int64_t>::max()
                          : static_cast<std::int64_t>(raw);
      slot->real = static_cast<double>(raw);
      return true;
    case FieldType::kInt8:
    case FieldType::kInt16:
    case FieldType::kInt32:
    case FieldType::kInt64: {
      const std::size_t n = wireSize(field.type);
      if (!cursor->little(n, &raw)) return false;
      // Sign-extend from n bytes.
      const unsigned shift = static_cast<unsigned>(64 - 8 * n);
      const std::int64_t value = static_cast<std::int64_t>(raw << shift) >> shift;
      slot->integer = value;
      slot->unsigned_ = value < 0 ? 0 : static_cast<std::uint64_t>(value);
      slot->real = static_cast<double>(value);
      return true;
    }
    case FieldType::kMessage:
      break;
  }
  return false;
}

FieldType FieldReader::type(std::size_t i) const {
  return found(i) ? static_cast<FieldType>(slots_[i].type) : FieldType::kMessage;
}

namespace {

bool isNumber(int type) {
  return type >= static_cast<int>(FieldType::kBool) &&
         type <= static_cast<int>(FieldType::kFloat64);
}

bool isSigned(int type) {
  return type == static_cast<int>(FieldType::kInt8) ||
         type == static_cast<int>(FieldType::kInt16) ||
         type == static_cast<int>(FieldType::kInt32) || type == static_cast<int>(FieldType::kInt64);
}

}  // namespace

bool FieldReader::number(std::size_t i, double* out) const {
  if (!isNumber(slots_[i].type)) return false;
  *out = slots_[i].real;
  return true;
}

bool FieldReader::unsignedInteger(std::size_t i, std::uint32_t* out) const {
  const Slot& s = slots_[i];
  if (!isNumber(s.type)) return false;
  constexpr double kMax = std::numeric_limits<std::uint32_t>::max();
  if (s.is_float) {
    if (!(s.real >= 0.0 && s.real <= kMax && std::floor(s.real) == s.real)) return false;
    *out = static_cast<std::uint32_t>(s.real);
    return true;
  }
  if (isSigned(s.type) ? (s.integer < 0 || s.integer > static_cast<std::int64_t>(kMax))
                       : s.unsigned_ > std::numeric_limits<std::uint32_t>::max()) {
    return false;
  }
  *out = static_cast<std::uint32_t>(isSigned(s.type) ? static_cast<std::uint64_t>(s.integer)
                                                     : s.unsigned_);
  return true;
}

bool FieldReader::signedInteger(std::size_t i, std::int32_t* out) const {
  const Slot& s = slots_[i];
  if (!isNumber(s.type)) return false;
  constexpr double kMin = std::numeric_limits<std::int32_t>::min();
  constexpr double kMax = std::numeric_limits<std::int32_t>::max();
  if (s.is_float) {
    if (!(s.real >= kMin && s.real <= kMax && std::floor(s.real) == s.real)) return false;
    *out = static_cast<std::int32_t>(s.real);
    return true;
  }
  if (isSigned(s.type) ? (s.integer < kMin || s.integer > kMax)
                       : s.unsigned_ > static_cast<std::uint64_t>(kMax)) {
    return false;
  }
  *out = static_cast<std::int32_t>(s.integer);
  return true;
}

bool FieldReader::boolean(std::size_t i, bool* out) const {
  if (!isNumber(slots_[i].type)) return false;
  *out = slots_[i].real != 0.0;
  return true;
}

bool FieldReader::time(std::size_t i, std::uint32_t* sec, std::uint32_t* nsec) const {
  const int t = slots_[i].type;
  if (t != static_cast<int>(FieldType::kTime) && t != static_cast<int>(FieldType::kDuration)) {
    return false;
  }
  *sec = slots_[i].sec;
  *nsec = slots_[i].nsec;
  return true;
}

bool FieldReader::text(std::size_t i, std::string* out) const {
  if (slots_[i].type != static_cast<int>(FieldType::kString)) return false;
  *out = slots_[i].text;
  return true;
}

}  // namespace wrapper
}  // namespace cbf_teleop
