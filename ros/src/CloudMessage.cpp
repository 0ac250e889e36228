// sensor_msgs/PointCloud2 decoded field by field: the layout is the message's own, whatever
// driver or filter wrote it.
#include "pipescan/ros/CloudMessage.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <optional>

#include "pipescan/core/Error.hpp"

namespace pipescan::ros {

namespace {

using sensor_msgs::PointField;

// Bytes of one value of a PointField datatype; 0 for an unknown type.
std::size_t typeSize(std::uint8_t type) {
  switch (type) {
    case PointField::INT8:
    case PointField::UINT8:
      return 1;
    case PointField::INT16:
    case PointField::UINT16:
      return 2;
    case PointField::INT32:
    case PointField::UINT32:
    case PointField::FLOAT32:
      return 4;
    case PointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

struct FieldReader {
  std::uint32_t offset = 0;
  std::uint8_t type = 0;
  bool swap = false;  // the message's byte order is not this machine's (x86-64: little)

  double read(const std::uint8_t* point) const {
    std::array<std::uint8_t, 8> b{};
    const std::size_t n = typeSize(type);
    std::memcpy(b.data(), point + offset, n);
    if (swap)
      for (std::size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
    return decode(b.data());
  }

 private:
  double decode(const std::uint8_t* b) const {
    auto as = [b](auto v) {
      std::memcpy(&v, b, sizeof v);
      return static_cast<double>(v);
    };
    switch (type) {
      case PointField::INT8:
        return as(std::int8_t{});
      case PointField::UINT8:
        return as(std::uint8_t{});
      case PointField::INT16:
        return as(std::int16_t{});
      case PointField::UINT16:
        return as(std::uint16_t{});
      case PointField::INT32:
        return as(std::int32_t{});
      case PointField::UINT32:
        return as(std::uint32_t{});
      case PointField::FLOAT32:
        return as(float{});
      default:
        return as(double{});
    }
  }
};

// The first field named one of `names`, checked to lie inside the point.
std::optional<FieldReader> findField(const sensor_msgs::PointCloud2& msg,
                                     std::initializer_list<const char*> names) {
  for (const char* name : names)
    for (const PointField& f : msg.fields) {
      if (f.name != name) continue;
      const std::size_t size = typeSize(f.datatype);
      if (size == 0)
        throw core::InputError(core::str("field '", f.name, "' has an unknown datatype ",
                                         static_cast<int>(f.datatype)));
      if (std::size_t{f.offset} + size > msg.point_step)
        throw core::InputError(core::str("field '", f.name, "' (offset ", f.offset, ", ", size,
                                         " bytes) lies outside the point (point_step ",
                                         msg.point_step, ")"));
      return FieldReader{f.offset, f.datatype, msg.is_bigendian != 0};
    }
  return std::nullopt;
}

FieldReader requireField(const sensor_msgs::PointCloud2& msg, const char* name) {
  if (auto f = findField(msg, {name})) return *f;
  std::string have;
  for (const PointField& f : msg.fields) have += (have.empty() ? "" : " ") + f.name;
  throw core::InputError(core::str("the cloud has no field '", name,
                                   "' (its fields: ", have.empty() ? "none" : have, ")"));
}

void checkLayout(const sensor_msgs::PointCloud2& msg) {
  const std::uint64_t row = std::uint64_t{msg.width} * msg.point_step;
  if (msg.width > 0 && msg.point_step == 0)
    throw core::InputError("point_step is 0 for a cloud with points");
  if (row > msg.row_step)
    throw core::InputError(core::str("row_step ", msg.row_step, " is shorter than width ",
                                     msg.width, " x point_step ", msg.point_step));
  const std::uint64_t need = std::uint64_t{msg.row_step} * msg.height;
  if (msg.height > 0 && need - msg.row_step + row > msg.data.size())
    throw core::InputError(core::str("data holds ", msg.data.size(), " bytes, the header says ",
                                     msg.height, " rows of ", msg.row_step, " bytes"));
}

}  // namespace

core::LabelledCloud decodeCloud(const sensor_msgs::PointCloud2& msg) {
  const FieldReader x = requireField(msg, "x"), y = requireField(msg, "y"),
                    z = requireField(msg, "z");
  const auto intensity = findField(msg, {"intensity", "i"});
  const auto line = findField(msg, {"line", "ring"});
  const auto t = findField(msg, {"t", "time"});
  checkLayout(msg);
  core::LabelledCloud cloud;
  cloud.reserve(std::size_t{msg.width} * msg.height);
  for (std::uint32_t r = 0; r < msg.height; ++r)
    for (std::uint32_t c = 0; c < msg.width; ++c) {
      const std::uint8_t* p =
          msg.data.data() + std::size_t{r} * msg.row_step + std::size_t{c} * msg.point_step;
      core::LabelledPoint q;
      const double px = x.read(p), py = y.read(p), pz = z.read(p);
      if (!std::isfinite(px) || !std::isfinite(py) || !std::isfinite(pz)) continue;
      q.x = static_cast<float>(px), q.y = static_cast<float>(py), q.z = static_cast<float>(pz);
      if (intensity) q.intensity = static_cast<float>(intensity->read(p));
      if (line) {
        const double l = line->read(p);  // NaN or out of range: no line
        q.line = l >= 0 && l < 4e9 ? static_cast<std::uint32_t>(l) : 0;
      }
      if (t) q.t = static_cast<float>(t->read(p));
      cloud.push_back(q);
    }
  return cloud;
}

}  // namespace pipescan::ros
