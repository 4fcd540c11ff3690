#include "core/image.hpp"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <openexr.h>
#include <png.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <string>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"

namespace fs = std::filesystem;

namespace hcsl {
namespace {

void check_readable(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path.string(), "file not found");
  if (fs::is_directory(path, ec)) throw IoError(path.string(), "is a directory, not a file");
}

void check_writable_image(const fs::path& path, const Image& image) {
  if (image.width < 0 || image.height < 0 ||
      image.data.size() != static_cast<std::size_t>(image.width) * image.height) {
    throw ValueError("image size " + std::to_string(image.width) + "x" +
                     std::to_string(image.height) + " does not match its " +
                     std::to_string(image.data.size()) + " pixels");
  }
  if (image.width == 0 || image.height == 0) {
    throw IoError(path.string(), "cannot write an empty image");
  }
}

// ---- libpng plumbing. libpng reports errors by longjmp, so the functions that call it with a
// setjmp in effect hold only trivially destructible locals; C++ objects live in the callers.

struct PngError {
  char message[256] = "unknown libpng error";
};

[[noreturn]] void png_error_handler(png_structp png, png_const_charp message) {
  auto* err = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(err->message, sizeof(err->message), "%s", message);
  png_longjmp(png, 1);
}

void png_warning_handler(png_structp, png_const_charp) {}  // Warnings are not errors.

using FilePtr = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;

// Writes `rows` (already in PNG byte order). Returns false on error, message in `err`.
bool png_write_rows(std::FILE* fp, png_uint_32 w, png_uint_32 h, int bits, png_bytepp rows,
                    PngError* err, int color_type = PNG_COLOR_TYPE_GRAY) {
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, err, png_error_handler, png_warning_handler);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, fp);
  png_set_IHDR(png, info, w, h, bits, color_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

// Owns a read struct; destroyed by the caller, never across a longjmp.
struct PngReader {
  png_structp png = nullptr;
  png_infop info = nullptr;
  PngError err;
  ~PngReader() {
    if (png != nullptr) png_destroy_read_struct(&png, info != nullptr ? &info : nullptr, nullptr);
  }
};

struct PngLayout {
  png_uint_32 width = 0;
  png_uint_32 height = 0;
  int bits = 0;       // Sample depth after the transforms: 8 or 16.
  int file_bits = 0;  // Reported to the caller.
  std::size_t row_bytes = 0;
};

// Reads the header and sets up the conversion to one gray channel of stored integers.
bool png_read_layout(PngReader* r, std::FILE* fp, PngLayout* out) {
  if (setjmp(png_jmpbuf(r->png))) return false;
  png_init_io(r->png, fp);
  png_set_sig_bytes(r->png, 8);
  png_read_info(r->png, r->info);
  const int color = png_get_color_type(r->png, r->info);
  const int depth = png_get_bit_depth(r->png, r->info);
  out->file_bits = depth;
  if (color == PNG_COLOR_TYPE_PALETTE) {
    png_set_palette_to_rgb(r->png);  // Also turns tRNS into alpha, stripped below.
    out->file_bits = 8;
  } else if (depth < 8) {
    png_set_packing(r->png);  // One byte per pixel, values kept (no rescaling to 0..255).
  }
  if ((color & PNG_COLOR_MASK_COLOR) != 0) {
    png_set_rgb_to_gray(r->png, PNG_ERROR_ACTION_NONE, -1.0, -1.0);
  }
  if ((color & PNG_COLOR_MASK_ALPHA) != 0 || color == PNG_COLOR_TYPE_PALETTE) {
    png_set_strip_alpha(r->png);
  }
  png_set_interlace_handling(r->png);
  png_read_update_info(r->png, r->info);
  if (png_get_channels(r->png, r->info) != 1) png_error(r->png, "cannot convert to one channel");
  out->width = png_get_image_width(r->png, r->info);
  out->height = png_get_image_height(r->png, r->info);
  out->bits = png_get_bit_depth(r->png, r->info);
  out->row_bytes = png_get_rowbytes(r->png, r->info);
  return true;
}

bool png_read_rows(PngReader* r, png_bytepp rows) {
  if (setjmp(png_jmpbuf(r->png))) return false;
  png_read_image(r->png, rows);
  png_read_end(r->png, nullptr);
  return true;
}

}  // namespace

Image::Image(int width_px, int height_px, float fill) : width(width_px), height(height_px) {
  if (width_px < 0 || height_px < 0) {
    throw ValueError("image size " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                     " is negative");
  }
  data.assign(static_cast<std::size_t>(width_px) * height_px, fill);
}

void write_exr(const fs::path& path, const Image& image) {
  check_writable_image(path, image);
  write_atomically(path, [&](const fs::path& tmp) {
    try {
      Imf::Header header(image.width, image.height);
      header.compression() = Imf::ZIP_COMPRESSION;
      header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
      Imf::OutputFile file(tmp.c_str(), header);
      Imf::FrameBuffer frame;
      // OpenEXR takes a non-const base pointer but only reads through it when writing.
      char* base = reinterpret_cast<char*>(const_cast<float*>(image.data.data()));
      frame.insert("Y", Imf::Slice(Imf::FLOAT, base, sizeof(float),
                                   sizeof(float) * static_cast<std::size_t>(image.width)));
      file.setFrameBuffer(frame);
      file.writePixels(image.height);
    } catch (const std::exception& e) {
      throw IoError(path.string(), std::string("cannot write EXR: ") + e.what());
    }
  });
}

namespace {

// OpenEXRCore's strict header parse (exr_start_read) before Imf reads the file: it checks every
// attribute's size against its type and the file, so a corrupt header (a 2 GB "compression"
// attribute in a 370-byte file) is refused in microseconds instead of Imf allocating and
// filling it (tests/fuzz/open-reproducers/exr-opaque-attribute-timeout.exr took > 1 s).
void check_exr_header(const fs::path& path) {
  struct Messages {
    std::string last;
  } messages;
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.flags |= EXR_CONTEXT_FLAG_STRICT_HEADER;
  init.user_data = &messages;
  init.error_handler_fn = [](exr_const_context_t context, exr_result_t, const char* message) {
    void* user = nullptr;
    if (exr_get_user_data(context, &user) == EXR_ERR_SUCCESS && user != nullptr && message) {
      static_cast<Messages*>(user)->last = message;
    }
  };
  exr_context_t context = nullptr;
  const exr_result_t result = exr_start_read(&context, path.c_str(), &init);
  if (context != nullptr) exr_finish(&context);
  if (result != EXR_ERR_SUCCESS) {
    const std::string detail =
        messages.last.empty() ? exr_get_default_error_message(result) : messages.last;
    throw IoError(path.string(), "cannot read EXR: invalid header (" + detail + ")");
  }
}

}  // namespace

Image read_exr(const fs::path& path) {
  check_readable(path);
  check_exr_header(path);
  try {
    Imf::InputFile file(path.c_str());
    const Imf::Header& header = file.header();
    const Imf::ChannelList& channels = header.channels();
    int count = 0;
    for (auto it = channels.begin(); it != channels.end(); ++it) ++count;
    if (count != 1) {
      throw IoError(path.string(), "expected exactly one channel, found " + std::to_string(count));
    }
    const std::string name = channels.begin().name();  // "Y" or whatever the only one is.
    const Imf::Channel& channel = channels.begin().channel();
    if (channel.xSampling != 1 || channel.ySampling != 1) {
      throw IoError(path.string(), "subsampled channel '" + name + "' is not supported");
    }
    const Imath::Box2i dw = header.dataWindow();
    if (dw != header.displayWindow()) {
      throw IoError(path.string(), "data window does not match the display window");
    }
    const std::int64_t w = std::int64_t{dw.max.x} - dw.min.x + 1;
    const std::int64_t h = std::int64_t{dw.max.y} - dw.min.y + 1;
    if (w <= 0 || h <= 0 || w > std::numeric_limits<int>::max() ||
        h > std::numeric_limits<int>::max()) {
      throw IoError(path.string(), "invalid data window");
    }
    Image image(static_cast<int>(w), static_cast<int>(h));
    Imf::FrameBuffer frame;
    // Requesting FLOAT makes OpenEXR convert HALF and UINT channels.
    frame.insert(name, Imf::Slice::Make(Imf::FLOAT, image.data.data(), dw));
    file.setFrameBuffer(frame);
    file.readPixels(dw.min.y, dw.max.y);
    return image;
  } catch (const IoError&) {
    throw;
  } catch (const std::exception& e) {
    throw IoError(path.string(), std::string("cannot read EXR: ") + e.what());
  }
}

void write_png(const fs::path& path, const Image& image, int bits) {
  if (bits != 8 && bits != 16) {
    throw ValueError("PNG bit depth must be 8 or 16, got " + std::to_string(bits));
  }
  check_writable_image(path, image);
  const std::size_t bytes_per_px = bits == 16 ? 2 : 1;
  const float max_value = bits == 16 ? 65535.0f : 255.0f;
  std::vector<png_byte> bytes(image.data.size() * bytes_per_px);
  for (std::size_t i = 0; i < image.data.size(); ++i) {
    const float v = image.data[i];
    const float clamped = std::isnan(v) ? 0.0f : std::clamp(std::round(v), 0.0f, max_value);
    const auto n = static_cast<unsigned>(clamped);
    if (bits == 16) {
      bytes[2 * i] = static_cast<png_byte>(n >> 8);  // PNG is big-endian.
      bytes[2 * i + 1] = static_cast<png_byte>(n & 0xffu);
    } else {
      bytes[i] = static_cast<png_byte>(n);
    }
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  const std::size_t stride = static_cast<std::size_t>(image.width) * bytes_per_px;
  for (std::size_t r = 0; r < rows.size(); ++r) rows[r] = bytes.data() + r * stride;

  write_atomically(path, [&](const fs::path& tmp) {
    FilePtr fp(std::fopen(tmp.c_str(), "wb"), &std::fclose);
    if (!fp) {
      throw IoError(path.string(), "cannot open for writing: " + std::string(std::strerror(errno)));
    }
    PngError err;
    if (!png_write_rows(fp.get(), static_cast<png_uint_32>(image.width),
                        static_cast<png_uint_32>(image.height), bits, rows.data(), &err)) {
      throw IoError(path.string(), std::string("cannot write PNG: ") + err.message);
    }
    if (std::fclose(fp.release()) != 0) {
      throw IoError(path.string(), "cannot write PNG: close failed");
    }
  });
}

void write_png_rgb8(const fs::path& path, int width, int height,
                    const std::vector<std::uint8_t>& rgb) {
  if (width <= 0 || height <= 0 || rgb.size() != static_cast<std::size_t>(width) * height * 3)
    throw ValueError(path.string() + ": an RGB image needs width x height x 3 bytes");
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  for (std::size_t r = 0; r < rows.size(); ++r)
    rows[r] = const_cast<png_bytep>(rgb.data() + r * static_cast<std::size_t>(width) * 3);
  write_atomically(path, [&](const fs::path& tmp) {
    FilePtr fp(std::fopen(tmp.c_str(), "wb"), &std::fclose);
    if (!fp)
      throw IoError(path.string(), "cannot open for writing: " + std::string(std::strerror(errno)));
    PngError err;
    if (!png_write_rows(fp.get(), static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
                        8, rows.data(), &err, PNG_COLOR_TYPE_RGB))
      throw IoError(path.string(), std::string("cannot write PNG: ") + err.message);
    if (std::fclose(fp.release()) != 0)
      throw IoError(path.string(), "cannot write PNG: close failed");
  });
}

Image read_png(const fs::path& path, int* bits_out) {
  check_readable(path);
  FilePtr fp(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!fp) throw IoError(path.string(), "cannot open: " + std::string(std::strerror(errno)));
  png_byte sig[8] = {};
  if (std::fread(sig, 1, sizeof(sig), fp.get()) != sizeof(sig) || png_sig_cmp(sig, 0, 8) != 0) {
    throw IoError(path.string(), "cannot read PNG: not a PNG file");
  }
  PngReader r;
  r.png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &r.err, png_error_handler, png_warning_handler);
  if (r.png != nullptr) r.info = png_create_info_struct(r.png);
  if (r.info == nullptr) throw IoError(path.string(), "cannot read PNG: out of memory");
  PngLayout layout;
  if (!png_read_layout(&r, fp.get(), &layout)) {
    throw IoError(path.string(), std::string("cannot read PNG: ") + r.err.message);
  }
  if (layout.width > static_cast<png_uint_32>(std::numeric_limits<int>::max()) ||
      layout.height > static_cast<png_uint_32>(std::numeric_limits<int>::max())) {
    throw IoError(path.string(), "cannot read PNG: image too large");
  }
  std::vector<png_byte> bytes(layout.row_bytes * layout.height);
  std::vector<png_bytep> rows(layout.height);
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = bytes.data() + i * layout.row_bytes;
  if (!png_read_rows(&r, rows.data())) {
    throw IoError(path.string(), std::string("cannot read PNG: ") + r.err.message);
  }
  Image image(static_cast<int>(layout.width), static_cast<int>(layout.height));
  for (std::size_t y = 0; y < layout.height; ++y) {
    const png_byte* row = rows[y];
    float* dst = image.data.data() + y * layout.width;
    for (std::size_t x = 0; x < layout.width; ++x) {
      dst[x] = layout.bits == 16 ? static_cast<float>((row[2 * x] << 8) | row[2 * x + 1])
                                 : static_cast<float>(row[x]);
    }
  }
  if (bits_out != nullptr) *bits_out = layout.file_bits;
  return image;
}

Image read_frame(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".exr") return read_exr(path);
  if (ext == ".png") return read_png(path);
  throw IoError(path.string(), "unsupported frame format '" + ext + "' (expected .exr or .png)");
}

void write_png_normalized(const fs::path& path, const Image& image, float lo, float hi) {
  Image scaled(image.width, image.height);
  if (hi > lo) {
    const float scale = 255.0f / (hi - lo);
    for (std::size_t i = 0; i < image.data.size() && i < scaled.data.size(); ++i) {
      scaled.data[i] = (image.data[i] - lo) * scale;
    }
  }
  write_png(path, scaled, 8);
}

}  // namespace hcsl
