#include "pipescan/core/LabelledCloud.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"

namespace pipescan::core {
namespace {

struct Field {
  const char* name;
  std::uint8_t datatype;
  std::size_t offset;
};

const Field kFields[] = {
    {"x", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, x)},
    {"y", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, y)},
    {"z", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, z)},
    {"intensity", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, intensity)},
    {"label", pcl::PCLPointField::UINT32, offsetof(LabelledPoint, label)},
    {"instance", pcl::PCLPointField::UINT32, offsetof(LabelledPoint, instance)},
    {"line", pcl::PCLPointField::UINT32, offsetof(LabelledPoint, line)},
    {"t", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, t)},
    {"gx", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, gx)},
    {"gy", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, gy)},
    {"gz", pcl::PCLPointField::FLOAT32, offsetof(LabelledPoint, gz)},
};

static_assert(sizeof(LabelledPoint) == 44, "LabelledPoint must be packed 4-byte fields");

pcl::PCLPointCloud2 toCloud2(const LabelledCloud& cloud) {
  pcl::PCLPointCloud2 c;
  c.height = 1;
  c.width = static_cast<std::uint32_t>(cloud.size());
  c.is_bigendian = false;
  c.is_dense = true;
  c.point_step = sizeof(LabelledPoint);
  c.row_step = c.point_step * c.width;
  for (const Field& f : kFields) {
    pcl::PCLPointField field;
    field.name = f.name;
    field.offset = static_cast<std::uint32_t>(f.offset);
    field.datatype = f.datatype;
    field.count = 1;
    c.fields.push_back(field);
  }
  c.data.resize(cloud.size() * sizeof(LabelledPoint));
  if (!cloud.empty()) std::memcpy(c.data.data(), cloud.data(), c.data.size());
  return c;
}

// The length of a binary PLY file as its header declares it (0 if the header is not whole).
std::uintmax_t plyLength(const std::string& head) {
  const std::size_t end = head.find("end_header\n");
  if (end == std::string::npos) return 0;
  std::istringstream lines(head.substr(0, end));
  std::uintmax_t total = end + 11, count = 0, bytes_per = 0;
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string word, type;
    words >> word >> type;
    if (word == "element") {
      total += count * bytes_per;
      words >> count;
      bytes_per = 0;
    } else if (word == "property") {
      bytes_per += type == "double" || type == "float64"                                        ? 8
                   : type == "short" || type == "ushort" || type == "int16" || type == "uint16" ? 2
                   : type == "char" || type == "uchar" || type == "int8" || type == "uint8"     ? 1
                                                                                                : 4;
    }
  }
  return total + count * bytes_per;
}

}  // namespace

void writePcd(const LabelledCloud& cloud, const std::filesystem::path& path) {
  // PCL's header, then the points as PCL's writeBinary lays them (the blob as it is), written
  // by writeFileAtomic: writeBinary maps the file into memory, and a full disk then kills the
  // process with SIGBUS instead of returning an error.
  const pcl::PCLPointCloud2 c = toCloud2(cloud);
  const std::string header = pcl::PCDWriter().generateHeaderBinary(c, Eigen::Vector4f::Zero(),
                                                                   Eigen::Quaternionf::Identity()) +
                             "DATA binary\n";
  writeFileAtomic(path, {header, std::string_view(reinterpret_cast<const char*>(c.data.data()),
                                                  c.data.size())});
}

void writePly(const LabelledCloud& cloud, const std::filesystem::path& path) {
  AtomicFile file(path);
  pcl::PLYWriter writer;
  if (writer.writeBinary(file.tempPath().string(), toCloud2(cloud)) != 0)
    throw std::runtime_error(str(path.string(), ": cannot write PLY"));
  // PLYWriter does not check its stream: a full disk leaves a short file and success. Its
  // header declares every element and property, so the file is whole when it is exactly as
  // long as the header says.
  std::string head(8192, '\0');
  {
    std::ifstream in(file.tempPath(), std::ios::binary);
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
  }
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file.tempPath(), ec);
  if (ec || size != plyLength(head)) {
    // PLYWriter keeps errno to itself: a folder with no space left says why.
    const auto space = std::filesystem::space(file.tempPath().parent_path(), ec);
    const std::string reason = !ec && space.available == 0 ? std::strerror(ENOSPC)
                                                           : std::string("the file came out short");
    throw std::runtime_error(str(path.string(), ": cannot write PLY (", reason, ")"));
  }
  file.commit();
}

namespace {

// Largest PCD we read: about 150 times a mission scan of the paper's device (~7 MB).
constexpr std::uintmax_t kMaxPcdBytes = std::uintmax_t(1) << 30;

// The header checked before PCL reads it: only PCD's own lines, each well formed (SIZE, TYPE
// and COUNT one per field, sizes 1/2/4/8, types I/U/F, POINTS = WIDTH x HEIGHT, DATA ascii,
// binary or binary_compressed), and no more points than the file can hold: binary, its bytes;
// LZF-compressed, ~100 times them; ASCII, 2 characters per 4-byte field. PCL's own reader
// allocates what a header declares before reading a point, and the fuzzers found headers that
// made it allocate 12 GB, throw, or corrupt the heap. PCL parses the header itself afterwards.
void checkHeader(const std::filesystem::path& path, std::uintmax_t file_bytes) {
  std::string head(std::size_t(1) << 16, '\0');
  {
    std::ifstream in(path, std::ios::binary);
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
  }
  std::istringstream lines(head);
  std::string line, data;
  int number = 0;
  auto fail = [&](const std::string& why) {
    throw InputError(str("not a PCD file we read: ", why), path.string(), number);
  };
  auto whole = [&](const std::string& word, double max) {
    char* end = nullptr;
    const double v = std::strtod(word.c_str(), &end);
    if (word.empty() || *end != '\0' || !(v >= 0 && v <= max) || v != std::floor(v))
      fail(str("'", word.substr(0, 20), "' is not a whole number up to ", max));
    return v;
  };
  std::vector<std::string> fields, types;
  std::vector<double> sizes, counts;
  double width = -1, height = -1, points = -1;
  while (data.empty() && std::getline(lines, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key, word;
    words >> key;
    std::vector<std::string> rest;
    while (words >> word) rest.push_back(word);
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") {
      fields = rest;
    } else if (key == "SIZE") {
      for (const auto& w : rest) sizes.push_back(whole(w, 8));
    } else if (key == "TYPE") {
      types = rest;
    } else if (key == "COUNT") {
      for (const auto& w : rest) counts.push_back(whole(w, 1e6));
    } else if (key == "WIDTH" && rest.size() == 1) {
      width = whole(rest[0], 1e12);
    } else if (key == "HEIGHT" && rest.size() == 1) {
      height = whole(rest[0], 1e12);
    } else if (key == "POINTS" && rest.size() == 1) {
      points = whole(rest[0], 1e12);
    } else if (key == "DATA" && rest.size() == 1) {
      data = rest[0];
    } else {
      fail(str("'", line.substr(0, 40), "' is not a PCD header line"));
    }
  }
  if (data.empty()) fail("no DATA line in its first 64 kB");
  if (data != "ascii" && data != "binary" && data != "binary_compressed")
    fail(str("DATA ", data.substr(0, 20), " (ascii, binary or binary_compressed)"));
  if (fields.empty() || sizes.size() != fields.size() || types.size() != fields.size() ||
      (!counts.empty() && counts.size() != fields.size()))
    fail("FIELDS, SIZE, TYPE and COUNT must list the same number of fields");
  double point_step = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const double size = sizes[i], count = counts.empty() ? 1.0 : counts[i];
    if (!(size == 1 || size == 2 || size == 4 || size == 8) || count < 1 ||
        (types[i] != "I" && types[i] != "U" && types[i] != "F"))
      fail(str("field '", fields[i].substr(0, 20), "' has SIZE ", size, ", TYPE ",
               types[i].substr(0, 4), ", COUNT ", count));
    point_step += size * count;
  }
  if (width < 0 || height < 0) fail("no WIDTH or HEIGHT line");
  if (points >= 0 && points != width * height) fail("POINTS is not WIDTH x HEIGHT");
  const long double declared = static_cast<long double>(width) * height * point_step;
  const long double can_hold = data == "binary"              ? file_bytes
                               : data == "binary_compressed" ? 128.0L * file_bytes
                                                             : 2.0L * file_bytes;
  if (declared > can_hold || declared > static_cast<long double>(kMaxPcdBytes))
    throw InputError(str("the header declares ", static_cast<double>(declared),
                         " bytes of points, more than the file's ", file_bytes, " can hold"),
                     path.string());
}

}  // namespace

void quietPclConsole() {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
}

LabelledCloud readPcd(const std::filesystem::path& path) {
  // A folder or a device would send PCL's header reader into an endless loop, and PCL
  // allocates what the header declares before it reads a point: both are checked first.
  const std::uintmax_t file_bytes = checkInputFile(path, kMaxPcdBytes);
  checkHeader(path, file_bytes);
  // PCL's reader prints its own lines for what InputError says below in one.
  quietPclConsole();
  pcl::PCLPointCloud2 c;
  pcl::PCDReader reader;
  // PCL 1.13's read() crashes on a file without a valid header: check the header first.
  {
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0, data_type = 0;
    unsigned int data_index = 0;
    pcl::PCLPointCloud2 header;
    // PCL's reader throws on some malformed headers (std::out_of_range from a FIELDS line
    // longer than its SIZE line): what it says goes into the input error.
    try {
      if (reader.readHeader(path.string(), header, origin, orientation, version, data_type,
                            data_index) != 0 ||
          header.fields.empty())
        throw InputError("not a PCD file (no valid header)", path.string());
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError(str("not a PCD file (PCL: ", e.what(), ")"), path.string());
    }
  }
  try {
    if (reader.read(path.string(), c) != 0 || c.data.size() < std::size_t(c.row_step) * c.height)
      throw InputError("not a readable PCD file", path.string());
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(str("not a readable PCD file (PCL: ", e.what(), ")"), path.string());
  }
  auto find = [&](const char* name) -> const pcl::PCLPointField* {
    for (const auto& f : c.fields)
      if (f.name == name) return &f;
    return nullptr;
  };
  for (const char* required : {"x", "y", "z"})
    if (!find(required)) throw InputError(str("PCD has no field '", required, "'"), path.string());
  LabelledCloud cloud(static_cast<std::size_t>(c.width) * c.height);
  for (const Field& f : kFields) {
    const pcl::PCLPointField* src = find(f.name);
    if (!src) continue;
    const bool is_float = src->datatype == pcl::PCLPointField::FLOAT32;
    const bool is_uint = src->datatype == pcl::PCLPointField::UINT32;
    if (!(is_float && f.datatype == pcl::PCLPointField::FLOAT32) &&
        !(is_uint && f.datatype == pcl::PCLPointField::UINT32))
      throw InputError(str("PCD field '", f.name, "' has an unexpected type"), path.string());
    // The header's SIZE line can make a field overrun its point or the data (a fuzz finding).
    if (std::uintmax_t(src->offset) + 4 > c.point_step ||
        (!cloud.empty() &&
         std::uintmax_t(cloud.size() - 1) * c.point_step + src->offset + 4 > c.data.size()))
      throw InputError(str("PCD field '", f.name, "' lies outside its points (check SIZE)"),
                       path.string());
    for (std::size_t i = 0; i < cloud.size(); ++i)
      std::memcpy(reinterpret_cast<char*>(&cloud[i]) + f.offset,
                  c.data.data() + i * c.point_step + src->offset, 4);
  }
  return cloud;
}

}  // namespace pipescan::core
