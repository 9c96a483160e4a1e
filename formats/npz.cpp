#include "formats/npz.h"

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <set>

#include "core/error.h"

namespace svr::npz {
namespace {

constexpr std::uint32_t kLocalHeaderSignature = 0x04034b50;
constexpr std::uint32_t kCentralHeaderSignature = 0x02014b50;
constexpr std::uint32_t kEndSignature = 0x06054b50;
constexpr std::uint32_t kZip64EndSignature = 0x06064b50;
constexpr std::uint32_t kZip64LocatorSignature = 0x07064b50;
constexpr std::size_t kLocalHeaderSize = 30;
constexpr std::size_t kCentralHeaderSize = 46;
constexpr std::size_t kEndSize = 22;
constexpr std::size_t kZip64EndSize = 56;
constexpr std::size_t kZip64LocatorSize = 20;
constexpr std::size_t kMaxCommentSize = 0xffff;
constexpr std::uint16_t kZip64ExtraId = 0x0001;
constexpr std::uint16_t kVersionNeeded = 20;
constexpr std::uint16_t kVersionNeededZip64 = 45;
constexpr std::uint16_t kMadeByUnix = 3 << 8;
constexpr std::uint32_t kRegularFileMode = 0100644u << 16;
constexpr std::uint16_t kDosDate1980 = (1 << 5) | 1;  // 1980-01-01; the time 00:00 is 0
constexpr std::uint16_t kEncryptedFlag = 0x1;
constexpr std::uint16_t kUtf8NameFlag = 0x800;
constexpr std::uint16_t kStored = 0;
constexpr std::uint16_t kDeflated = 8;
constexpr std::uint16_t kMarker16 = 0xffff;
constexpr std::uint32_t kMarker32 = 0xffffffff;
// Deflate produces at most 258 bytes per 2 bits of input.
constexpr std::uint64_t kMaxDeflateRatio = 1032;
constexpr std::size_t kZlibChunk = std::size_t{1} << 30;

std::string quoted(std::string_view text) {
  std::string out = "'";
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    out += byte >= 0x20 && byte != 0x7f ? c : '?';
  }
  return out + "'";
}

std::string hex32(std::uint32_t value) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string text = "0x";
  for (int shift = 28; shift >= 0; shift -= 4) text += kHex[(value >> shift) & 0xf];
  return text;
}

std::uint64_t read_le(std::string_view bytes, std::size_t position, std::size_t width) {
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < width; ++i) {
    value |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[position + i])) << (8 * i);
  }
  return value;
}
std::uint16_t read16(std::string_view bytes, std::size_t position) {
  return static_cast<std::uint16_t>(read_le(bytes, position, 2));
}
std::uint32_t read32(std::string_view bytes, std::size_t position) {
  return static_cast<std::uint32_t>(read_le(bytes, position, 4));
}
std::uint64_t read64(std::string_view bytes, std::size_t position) {
  return read_le(bytes, position, 8);
}

void write_le(std::string& out, std::uint64_t value, std::size_t width) {
  for (std::size_t i = 0; i < width; ++i) out += static_cast<char>((value >> (8 * i)) & 0xff);
}
void write16(std::string& out, std::uint64_t value) { write_le(out, value, 2); }
void write32(std::string& out, std::uint64_t value) { write_le(out, value, 4); }
void write64(std::string& out, std::uint64_t value) { write_le(out, value, 8); }

std::uint32_t crc32_of(std::string_view bytes) {
  uLong crc = crc32_z(0, nullptr, 0);
  crc = crc32_z(crc, reinterpret_cast<const Bytef*>(bytes.data()), bytes.size());
  return static_cast<std::uint32_t>(crc);
}

struct Entry {
  std::string file_name;
  std::uint16_t flags = 0;
  std::uint16_t method = 0;
  std::uint32_t crc = 0;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint64_t local_header_offset = 0;
  std::uint64_t data_start = 0;
};

class ArchiveReader {
 public:
  ArchiveReader(std::string_view bytes, const std::string& where) : bytes_(bytes), where_(where) {}

  Entries read() {
    std::vector<Entry> entries = read_central_directory();
    locate_data(entries);
    Entries result;
    result.reserve(entries.size());
    for (const Entry& entry : entries) {
      const std::string data = extract(entry);
      const std::uint32_t crc = crc32_of(data);
      if (crc != entry.crc) {
        throw InputError("entry " + quoted(entry.file_name) + " is corrupt: its CRC-32 is " +
                             hex32(crc) + ", the archive says " + hex32(entry.crc),
                         where_);
      }
      std::string name = entry.file_name.substr(0, entry.file_name.size() - 4);
      result.emplace_back(std::move(name), npy::decode(data, where_ + ": " + entry.file_name));
    }
    return result;
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const {
    throw InputError("corrupt .npz (ZIP) archive: " + problem, where_);
  }

  // The bytes [offset, offset + length), which must lie within [0, limit).
  std::string_view slice(std::uint64_t offset, std::uint64_t length, std::uint64_t limit,
                         const char* what) const {
    if (offset > limit || length > limit - offset) {
      fail(std::string("the ") + what + " at byte " + std::to_string(offset) + " (" +
           std::to_string(length) + " bytes) runs past byte " + std::to_string(limit) +
           " (the file has " + std::to_string(bytes_.size()) + " bytes)");
    }
    return bytes_.substr(static_cast<std::size_t>(offset), static_cast<std::size_t>(length));
  }

  std::size_t find_end_record() const {
    if (bytes_.size() >= kEndSize) {
      const std::size_t last = bytes_.size() - kEndSize;
      const std::size_t first = last > kMaxCommentSize ? last - kMaxCommentSize : 0;
      for (std::size_t position = last + 1; position-- > first;) {
        if (read32(bytes_, position) == kEndSignature &&
            position + kEndSize + read16(bytes_, position + 20) == bytes_.size()) {
          return position;
        }
      }
    }
    throw InputError(
        "not a .npz (ZIP) archive, or a truncated one: no end of central directory record in its " +
            std::to_string(bytes_.size()) + " bytes",
        where_);
  }

  std::vector<Entry> read_central_directory() {
    const std::size_t end_offset = find_end_record();
    const std::string_view end = bytes_.substr(end_offset, kEndSize);
    std::uint64_t disk = read16(end, 4);
    std::uint64_t directory_disk = read16(end, 6);
    std::uint64_t entries_on_disk = read16(end, 8);
    std::uint64_t entry_count = read16(end, 10);
    std::uint64_t directory_size = read32(end, 12);
    std::uint64_t directory_offset = read32(end, 16);
    std::uint64_t directory_limit = end_offset;

    if (end_offset >= kZip64LocatorSize &&
        read32(bytes_, end_offset - kZip64LocatorSize) == kZip64LocatorSignature) {
      const std::size_t locator_offset = end_offset - kZip64LocatorSize;
      const std::string_view locator = bytes_.substr(locator_offset, kZip64LocatorSize);
      const std::uint64_t zip64_end_offset = read64(locator, 8);
      if (read32(locator, 4) != 0 || read32(locator, 16) > 1)
        fail("multi-disk archives are not supported");
      const std::string_view zip64_end =
          slice(zip64_end_offset, kZip64EndSize, locator_offset, "ZIP64 end record");
      if (read32(zip64_end, 0) != kZip64EndSignature) {
        fail("no ZIP64 end record at byte " + std::to_string(zip64_end_offset) +
             ", where its locator points");
      }
      disk = read32(zip64_end, 16);
      directory_disk = read32(zip64_end, 20);
      entries_on_disk = read64(zip64_end, 24);
      entry_count = read64(zip64_end, 32);
      directory_size = read64(zip64_end, 40);
      directory_offset = read64(zip64_end, 48);
      directory_limit = zip64_end_offset;
    }
    if (disk != 0 || directory_disk != 0 || entries_on_disk != entry_count) {
      fail("multi-disk archives are not supported");
    }
    const std::string_view directory =
        slice(directory_offset, directory_size, directory_limit, "central directory");
    directory_offset_ = directory_offset;
    if (entry_count > directory.size() / kCentralHeaderSize) {
      fail("the end record counts " + std::to_string(entry_count) + " entries, its " +
           std::to_string(directory.size()) + "-byte central directory cannot hold them");
    }

    std::vector<Entry> entries;
    entries.reserve(static_cast<std::size_t>(entry_count));
    std::set<std::string> names;
    std::size_t position = 0;
    for (std::uint64_t index = 0; index < entry_count; ++index) {
      const std::string_view fixed = directory.substr(position, kCentralHeaderSize);
      if (fixed.size() < kCentralHeaderSize)
        fail("the central directory ends inside entry " + std::to_string(index));
      if (read32(fixed, 0) != kCentralHeaderSignature) {
        fail("no central directory header at byte " + std::to_string(directory_offset + position));
      }
      const std::size_t name_size = read16(fixed, 28);
      const std::size_t extra_size = read16(fixed, 30);
      const std::size_t comment_size = read16(fixed, 32);
      if (name_size + extra_size + comment_size >
          directory.size() - position - kCentralHeaderSize) {
        fail("the central directory ends inside entry " + std::to_string(index));
      }
      Entry entry;
      entry.file_name = std::string(directory.substr(position + kCentralHeaderSize, name_size));
      entry.flags = read16(fixed, 8);
      entry.method = read16(fixed, 10);
      entry.crc = read32(fixed, 16);
      entry.compressed_size = read32(fixed, 20);
      entry.uncompressed_size = read32(fixed, 24);
      entry.local_header_offset = read32(fixed, 42);
      std::uint64_t start_disk = read16(fixed, 34);
      read_zip64_extra(directory.substr(position + kCentralHeaderSize + name_size, extra_size),
                       entry, start_disk);
      if (start_disk != 0) fail("multi-disk archives are not supported");
      position += kCentralHeaderSize + name_size + extra_size + comment_size;

      const std::string& file_name = entry.file_name;
      if (file_name.size() < 4 || file_name.compare(file_name.size() - 4, 4, ".npy") != 0) {
        throw InputError("entry " + quoted(file_name) +
                             " is not a .npy file: a .npz holds only \"<name>.npy\" entries",
                         where_);
      }
      if (!names.insert(file_name).second) fail("entry " + quoted(file_name) + " appears twice");
      if (entry.flags & kEncryptedFlag)
        throw InputError("entry " + quoted(file_name) + " is encrypted", where_);
      if (entry.method != kStored && entry.method != kDeflated) {
        throw InputError("entry " + quoted(file_name) + " uses compression method " +
                             std::to_string(entry.method) + "; supported: 0 (stored), 8 (deflate)",
                         where_);
      }
      entries.push_back(std::move(entry));
    }
    if (position != directory.size()) {
      fail(std::to_string(directory.size() - position) +
           " unexpected bytes after the last central directory entry");
    }
    return entries;
  }

  // ZIP64 moves each 32-bit field that reads 0xffffffff (and a 0xffff disk number) into
  // the 0x0001 extra field, in this order.
  void read_zip64_extra(std::string_view extra, Entry& entry, std::uint64_t& start_disk) const {
    const bool needed = entry.uncompressed_size == kMarker32 ||
                        entry.compressed_size == kMarker32 ||
                        entry.local_header_offset == kMarker32 || start_disk == kMarker16;
    if (!needed) return;
    std::size_t position = 0;
    while (extra.size() - position >= 4) {
      const std::uint16_t id = read16(extra, position);
      const std::size_t size = read16(extra, position + 2);
      position += 4;
      if (size > extra.size() - position) break;
      if (id == kZip64ExtraId) {
        const std::string_view field = extra.substr(position, size);
        std::size_t used = 0;
        const auto take = [&](std::uint64_t& value, std::uint64_t marker, std::size_t width) {
          if (value != marker) return;
          if (field.size() - used < width)
            fail("entry " + quoted(entry.file_name) + ": its ZIP64 extra field is too short");
          value = read_le(field, used, width);
          used += width;
        };
        take(entry.uncompressed_size, kMarker32, 8);
        take(entry.compressed_size, kMarker32, 8);
        take(entry.local_header_offset, kMarker32, 8);
        take(start_disk, kMarker16, 4);
        return;
      }
      position += size;
    }
    fail("entry " + quoted(entry.file_name) +
         " has 32-bit fields marked ZIP64 but no valid ZIP64 extra field");
  }

  // Finds each entry's data after its local header, all of it before the central directory
  // and no two entries sharing bytes (which would let a small file inflate many times).
  void locate_data(std::vector<Entry>& entries) const {
    const std::uint64_t limit = directory_offset_;
    for (Entry& entry : entries) {
      const std::string_view local =
          slice(entry.local_header_offset, kLocalHeaderSize, limit, "local header");
      if (read32(local, 0) != kLocalHeaderSignature) {
        fail("no local header for entry " + quoted(entry.file_name) + " at byte " +
             std::to_string(entry.local_header_offset));
      }
      const std::uint64_t name_start = entry.local_header_offset + kLocalHeaderSize;
      const std::string_view name = slice(name_start, read16(local, 26), limit, "local header");
      if (name != entry.file_name) {
        fail("the local header of entry " + quoted(entry.file_name) + " names " + quoted(name));
      }
      entry.data_start = name_start + name.size() + read16(local, 28);
      slice(entry.data_start, entry.compressed_size, limit, "data of an entry");
    }
    std::vector<const Entry*> by_offset;
    for (const Entry& entry : entries) by_offset.push_back(&entry);
    std::sort(by_offset.begin(), by_offset.end(), [](const Entry* a, const Entry* b) {
      return a->local_header_offset < b->local_header_offset;
    });
    for (std::size_t i = 1; i < by_offset.size(); ++i) {
      if (by_offset[i - 1]->data_start + by_offset[i - 1]->compressed_size >
          by_offset[i]->local_header_offset) {
        fail("entries " + quoted(by_offset[i - 1]->file_name) + " and " +
             quoted(by_offset[i]->file_name) + " overlap");
      }
    }
  }

  std::string extract(const Entry& entry) const {
    const std::string_view compressed =
        bytes_.substr(static_cast<std::size_t>(entry.data_start),
                      static_cast<std::size_t>(entry.compressed_size));
    if (entry.method == kStored) {
      if (entry.uncompressed_size != entry.compressed_size) {
        fail("stored entry " + quoted(entry.file_name) + " has a compressed size " +
             std::to_string(entry.compressed_size) + " unlike its size " +
             std::to_string(entry.uncompressed_size));
      }
      return std::string(compressed);
    }
    if (entry.uncompressed_size > kMaxDeflateRatio * (compressed.size() + 1)) {
      fail("entry " + quoted(entry.file_name) + " claims " +
           std::to_string(entry.uncompressed_size) + " bytes from " +
           std::to_string(compressed.size()) + " deflated bytes, more than deflate can produce");
    }
    return inflate_entry(entry, compressed);
  }

  // The output grows as it fills, so that a lying size costs no more than the real data.
  std::string inflate_entry(const Entry& entry, std::string_view compressed) const {
    const auto expected_size = static_cast<std::size_t>(entry.uncompressed_size);
    std::string out(std::min(expected_size, std::max<std::size_t>(4 * compressed.size(), 1 << 16)),
                    '\0');
    z_stream stream{};
    if (inflateInit2(&stream, -15) != Z_OK) throw InputError("zlib inflateInit2 failed", where_);
    struct Guard {
      z_stream& stream;
      ~Guard() { inflateEnd(&stream); }
    } guard{stream};

    const std::string name = quoted(entry.file_name);
    const char* input = compressed.data();
    std::size_t input_left = compressed.size();
    std::size_t produced = 0;
    for (;;) {
      if (stream.avail_in == 0 && input_left > 0) {
        stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(input));
        stream.avail_in = static_cast<uInt>(std::min(input_left, kZlibChunk));
        input += stream.avail_in;
        input_left -= stream.avail_in;
      }
      if (produced == out.size() && out.size() < expected_size) {
        out.resize(std::min(expected_size, 2 * out.size()));
      }
      stream.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
      stream.avail_out = static_cast<uInt>(std::min(out.size() - produced, kZlibChunk));
      const uInt room = stream.avail_out;
      const int status = inflate(&stream, Z_NO_FLUSH);
      produced += room - stream.avail_out;
      if (status == Z_STREAM_END) break;
      if (status == Z_OK) continue;
      if (status == Z_BUF_ERROR && produced == expected_size) {
        fail("entry " + name + " inflates to more than the " + std::to_string(expected_size) +
             " bytes its header says");
      }
      if (status == Z_BUF_ERROR) fail("the deflate stream of entry " + name + " is truncated");
      fail("the deflate stream of entry " + name + " is corrupt (" +
           (stream.msg ? stream.msg : "zlib error") + ")");
    }
    if (produced != expected_size) {
      fail("entry " + name + " inflates to " + std::to_string(produced) +
           " bytes, its header says " + std::to_string(expected_size));
    }
    if (stream.avail_in != 0 || input_left != 0) {
      fail("entry " + name + " has bytes after the end of its deflate stream");
    }
    return out;
  }

  std::string_view bytes_;
  const std::string& where_;
  std::uint64_t directory_offset_ = 0;
};

}  // namespace

std::string encode(const Entries& entries) {
  std::string out;
  std::string directory;
  std::set<std::string> names;
  for (const auto& [name, array] : entries) {
    const std::string file_name = name + ".npy";
    if (!names.insert(name).second)
      throw InputError("the .npz entry name " + quoted(name) + " repeats");
    if (file_name.size() > 0xffff)
      throw InputError("the .npz entry name " + quoted(name.substr(0, 60)) + "... is too long");
    const std::string data = npy::encode(array);
    const std::uint32_t crc = crc32_of(data);
    const std::uint64_t offset = out.size();
    const bool zip64_size = data.size() >= kMarker32;
    const bool zip64_offset = offset >= kMarker32;
    const std::uint16_t version = zip64_size || zip64_offset ? kVersionNeededZip64 : kVersionNeeded;
    const bool ascii = std::all_of(file_name.begin(), file_name.end(),
                                   [](char c) { return static_cast<unsigned char>(c) < 0x80; });
    const std::uint16_t flags = ascii ? 0 : kUtf8NameFlag;
    const std::uint64_t size_field = zip64_size ? kMarker32 : data.size();

    write32(out, kLocalHeaderSignature);
    write16(out, version);
    write16(out, flags);
    write16(out, kStored);
    write16(out, 0);
    write16(out, kDosDate1980);
    write32(out, crc);
    write32(out, size_field);
    write32(out, size_field);
    write16(out, file_name.size());
    write16(out, zip64_size ? 20 : 0);
    out += file_name;
    if (zip64_size) {
      write16(out, kZip64ExtraId);
      write16(out, 16);
      write64(out, data.size());
      write64(out, data.size());
    }
    out += data;

    std::string extra;
    if (zip64_size) {
      write64(extra, data.size());
      write64(extra, data.size());
    }
    if (zip64_offset) write64(extra, offset);
    if (!extra.empty()) {
      std::string field;
      write16(field, kZip64ExtraId);
      write16(field, extra.size());
      extra = field + extra;
    }
    write32(directory, kCentralHeaderSignature);
    write16(directory, kMadeByUnix | version);
    write16(directory, version);
    write16(directory, flags);
    write16(directory, kStored);
    write16(directory, 0);
    write16(directory, kDosDate1980);
    write32(directory, crc);
    write32(directory, size_field);
    write32(directory, size_field);
    write16(directory, file_name.size());
    write16(directory, extra.size());
    write16(directory, 0);  // comment
    write16(directory, 0);  // disk
    write16(directory, 0);  // internal attributes
    write32(directory, kRegularFileMode);
    write32(directory, zip64_offset ? kMarker32 : offset);
    directory += file_name;
    directory += extra;
  }

  const std::uint64_t count = entries.size();
  const std::uint64_t directory_offset = out.size();
  const std::uint64_t directory_size = directory.size();
  out += directory;
  if (count >= kMarker16 || directory_offset >= kMarker32 || directory_size >= kMarker32) {
    const std::uint64_t zip64_end_offset = out.size();
    write32(out, kZip64EndSignature);
    write64(out, kZip64EndSize - 12);
    write16(out, kMadeByUnix | kVersionNeededZip64);
    write16(out, kVersionNeededZip64);
    write32(out, 0);
    write32(out, 0);
    write64(out, count);
    write64(out, count);
    write64(out, directory_size);
    write64(out, directory_offset);
    write32(out, kZip64LocatorSignature);
    write32(out, 0);
    write64(out, zip64_end_offset);
    write32(out, 1);
  }
  write32(out, kEndSignature);
  write16(out, 0);
  write16(out, 0);
  write16(out, std::min<std::uint64_t>(count, kMarker16));
  write16(out, std::min<std::uint64_t>(count, kMarker16));
  write32(out, std::min<std::uint64_t>(directory_size, kMarker32));
  write32(out, std::min<std::uint64_t>(directory_offset, kMarker32));
  write16(out, 0);
  return out;
}

Entries decode(std::string_view bytes, const std::string& where) {
  return ArchiveReader(bytes, where).read();
}

const npy::Array* find(const Entries& entries, std::string_view name) {
  for (const auto& [entry_name, array] : entries)
    if (entry_name == name) return &array;
  return nullptr;
}

const npy::Array& need(const Entries& entries, const std::string& name, const std::string& file,
                       const std::string& where) {
  const npy::Array* array = find(entries, name);
  if (!array) throw InputError(file + " has no '" + name + "'", where);
  return *array;
}

std::vector<float> floats(const Entries& entries, const std::string& name, const std::vector<std::size_t>& shape,
                          const std::string& file, const std::string& where) {
  const npy::Array& array = need(entries, name, file, where);
  if (array.shape != shape)
    throw InputError("'" + name + "' is " + npy::shape_text(array.shape) + ", expected " + npy::shape_text(shape),
                     where);
  return array.to_float32(where + ": " + name);
}

std::string one_string(const Entries& entries, const std::string& name, const std::string& file,
                       const std::string& where) {
  const std::vector<std::string> values = need(entries, name, file, where).to_strings(where + ": " + name);
  if (values.size() != 1) throw InputError("'" + name + "' must be one string", where);
  return values[0];
}

int one_int(const Entries& entries, const std::string& name, const std::string& file, const std::string& where) {
  const std::vector<std::int32_t> values = need(entries, name, file, where).to_int32(where + ": " + name);
  if (values.size() != 1) throw InputError("'" + name + "' must be one integer", where);
  return values[0];
}

}  // namespace svr::npz
