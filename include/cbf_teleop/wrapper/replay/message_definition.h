// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

// Reading a serialised ROS 1 message by field name, with the definition it was written with:
// what lets the replay read a bag whatever version of a message type recorded it. rosbag stores
// the definition in every connection header (`message_definition`: the type's .msg text, then
// each type it uses, after a line of '=' and "MSG: package/Type"). No ROS header is needed.

namespace cbf_teleop {
namespace wrapper {

/// The built-in field types of ROS 1 messages, and kMessage for a field of a nested type.
enum class FieldType : std::uint8_t {
  kBool,
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat32,
  kFloat64,
  kString,
  kTime,
  kDuration,
  kMessage,
};
/// "bool", "int8", ..., "time", "duration", "message": a static string.
const char* toString(FieldType type);

/// A message definition, parsed: every type it names, with its fields in wire order (constants
/// are not serialised and are dropped).
class MessageDefinition {
 public:
  /// A field: its name, type, the nested type (an index into types(); kMessage only) and whether
  /// it is an array: kScalar, kVariableArray (a u32 count on the wire), or a fixed length ≥ 0.
  static constexpr long kScalar = -2;
  static constexpr long kVariableArray = -1;
  struct Field {
    std::string name;
    FieldType type = FieldType::kBool;
    int message = -1;
    long array = kScalar;
  };
  struct Type {
    std::string name;  ///< "package/Type".
    std::vector<Field> fields;
    bool fixed_size = true;    ///< Every message of it has `size` bytes.
    std::size_t size = 0;      ///< [bytes], when fixed_size.
    std::size_t min_size = 0;  ///< The fewest bytes a message of it takes.
  };

  /// Limits on what parse() accepts (a definition comes from a file that may be corrupt).
  static constexpr std::size_t kMaxTypes = 256;
  static constexpr std::size_t kMaxFieldsPerType = 1024;
  static constexpr long kMaxFixedArray = 1 << 20;

  /// Parses the definition `text` of `datatype` ("package/Type"): comments ('#' to the end of
  /// a line) and constants are dropped; `Header` is std_msgs/Header; a type name without a
  /// package is in the package of the type that uses it; `byte` is int8 and `char` uint8.
  /// False, with what and where in `why`, for a line that is not `type name` or a constant, an
  /// unknown or undefined type, a duplicate field or type, a type that contains itself, or more
  /// than the limits above. On false the definition is empty.
  bool parse(const std::string& datatype, const std::string& text, std::string* why);

  /// After parse(): the types, the root (the datatype) first.
  const std::vector<Type>& types() const { return types_; }

  /// The field at a dotted path of scalar fields from the root ("header.stamp", "position.x"),
  /// or null when the definition has no such field (a path through an array is not resolved).
  const Field* find(const std::string& path) const;

 private:
  bool resolveSizes(std::string* why);

  std::vector<Type> types_;
};

/// Picks chosen fields out of serialised messages of one definition. The paths are resolved once
/// (construction); read() then walks a message's bytes in wire order, skipping what is not
/// wanted and checking every length against the bytes there are.
class FieldReader {
 public:
  /// `paths`: dotted paths of scalar fields of a built-in type (see MessageDefinition::find()).
  /// A path the definition lacks, or that names a nested message, is left absent (found()).
  FieldReader(MessageDefinition definition, const std::vector<std::string>& paths);

  /// Whether the definition has path number `i` (in the order given to the constructor).
  bool found(std::size_t i) const { return slots_[i].type != kAbsent; }

  /// Reads one message of `size` bytes. False, with why, when the bytes do not fit the
  /// definition (too short, a length past the end, bytes left over); the values are then
  /// those of an earlier message or unset.
  bool read(const std::uint8_t* data, std::size_t size, std::string* why);

  /// The value of path `i` after a successful read(). Numbers convert to the asked type when
  /// the value fits it exactly enough (an integer type: the value is an integer in range; bool:
  /// any number, true when nonzero); time and duration are (sec, nsec); strings are text only.
  /// False when the path is absent or the value does not convert.
  bool number(std::size_t i, double* out) const;
  bool unsignedInteger(std::size_t i, std::uint32_t* out) const;
  bool signedInteger(std::size_t i, std::int32_t* out) const;
  bool boolean(std::size_t i, bool* out) const;
  bool time(std::size_t i, std::uint32_t* sec, std::uint32_t* nsec) const;
  bool text(std::size_t i, std::string* out) const;

  /// The type of path `i` in the definition (kMessage also for an absent path).
  FieldType type(std::size_t i) const;

 private:
  static constexpr int kAbsent = -1;
  /// One wanted field's value: the type (kAbsent or a FieldType), the raw number or time.
  struct Slot {
    int type = kAbsent;
    bool is_float = false;
    double real = 0.0;
    std::int64_t integer = 0;     ///< Signed types and bool.
    std::uint64_t unsigned_ = 0;  ///< Unsigned types.
    std::uint32_t sec = 0, nsec = 0;
    std::string text;
  };
  /// What to do with each field of one occurrence of a type: capture into a slot, descend into a
  /// nested plan, or skip.
  struct Plan {
    int type = 0;
    std::vector<int> slot;   ///< Per field: slot index, or −1.
    std::vector<int> child;  ///< Per field: index into children, or −1.
    std::vector<Plan> children;
  };
  class Cursor;

  bool walk(const Plan& plan, Cursor* cursor);
  bool skipField(const MessageDefinition::Field& field, Cursor* cursor) const;
  bool skipValue(FieldType type, int message, Cursor* cursor) const;
  bool capture(const MessageDefinition::Field& field, Slot* slot, Cursor* cursor);

  MessageDefinition definition_;
  Plan plan_;
  std::vector<Slot> slots_;
};

}  // namespace wrapper
}  // namespace cbf_teleop
