// Writes the binary seeds of the fuzz corpora that need hcsl's or the libraries' writers:
// <corpus>/exr/ (hcsl's own frames, and OpenEXR variants: half and uint pixels, every
// compression, two channels, a subsampled channel, an offset data window, a tiled file),
// <corpus>/png/ (hcsl's 8-bit, 16-bit and RGB writers) and <corpus>/vdb/ (hcsl's grid files,
// an integer grid, an active tile, a grid without hcsl's size metadata). Run once by hand:
//   build/bin/fuzz_make_seeds tests/fuzz/corpus
// tests/fuzz/make_seeds.py writes the rest (PNG colour types, IDX, CSV).
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfTiledOutputFile.h>
#include <half.h>
#include <openvdb/openvdb.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/image.hpp"
#include "scene/vdb_io.hpp"

namespace fs = std::filesystem;

namespace {

hcsl::Image ramp(int width, int height) {
  hcsl::Image image(width, height);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) image.at(r, c) = static_cast<float>(r * width + c) * 17.0f;
  return image;
}

// An EXR written by OpenEXR directly: `channels` channels of `type`, with `compression`.
void write_exr_variant(const fs::path& path, Imf::PixelType type, Imf::Compression compression,
                       int channels = 1, int x_sampling = 1, bool offset_window = false) {
  const int width = 4, height = 4;
  Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(width - 1, height - 1));
  Imath::Box2i data =
      offset_window ? Imath::Box2i(Imath::V2i(1, 1), Imath::V2i(width, height)) : display;
  Imf::Header header(display, data);
  header.compression() = compression;
  std::vector<std::vector<float>> f(static_cast<std::size_t>(channels),
                                    std::vector<float>(width * height, 0.5f));
  std::vector<std::vector<unsigned>> u(static_cast<std::size_t>(channels),
                                       std::vector<unsigned>(width * height, 7u));
  std::vector<std::vector<Imath::half>> halfs(static_cast<std::size_t>(channels),
                                              std::vector<Imath::half>(width * height, 0.75f));
  Imf::FrameBuffer frame;
  for (int ch = 0; ch < channels; ++ch) {
    std::string name = ch == 0 ? "Y" : "A";
    header.channels().insert(name, Imf::Channel(type, x_sampling, 1));
    // The frame buffer's slice type must be the channel's type when writing.
    char* base = type == Imf::UINT   ? reinterpret_cast<char*>(u[ch].data())
                 : type == Imf::HALF ? reinterpret_cast<char*>(halfs[ch].data())
                                     : reinterpret_cast<char*>(f[ch].data());
    const std::size_t stride = type == Imf::UINT   ? sizeof(unsigned)
                               : type == Imf::HALF ? sizeof(Imath::half)
                                                   : sizeof(float);
    base -= (data.min.x + data.min.y * width) * static_cast<std::ptrdiff_t>(stride);
    frame.insert(name, Imf::Slice(type, base, stride * x_sampling, stride * width, x_sampling, 1));
  }
  Imf::OutputFile file(path.c_str(), header);
  file.setFrameBuffer(frame);
  file.writePixels(height);
}

void write_tiled_exr(const fs::path& path) {
  const int width = 4, height = 4;
  Imf::Header header(width, height);
  header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
  header.setTileDescription(Imf::TileDescription(2, 2, Imf::ONE_LEVEL));
  std::vector<float> pixels(width * height, 0.25f);
  Imf::TiledOutputFile file(path.c_str(), header);
  Imf::FrameBuffer frame;
  frame.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(pixels.data()), sizeof(float),
                               sizeof(float) * width));
  file.setFrameBuffer(frame);
  file.writeTiles(0, file.numXTiles() - 1, 0, file.numYTiles() - 1);
}

void write_grid_file(const fs::path& path, openvdb::GridBase::Ptr grid) {
  openvdb::io::File file(path.string());
  file.write({grid});
  file.close();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
    return 2;
  }
  const fs::path corpus = argv[1];
  for (const char* sub : {"exr", "png", "vdb"}) fs::create_directories(corpus / sub);

  hcsl::write_exr(corpus / "exr" / "hcsl-float-zip.exr", ramp(4, 3));
  write_exr_variant(corpus / "exr" / "half-none.exr", Imf::HALF, Imf::NO_COMPRESSION);
  write_exr_variant(corpus / "exr" / "half-rle.exr", Imf::HALF, Imf::RLE_COMPRESSION);
  write_exr_variant(corpus / "exr" / "float-zips.exr", Imf::FLOAT, Imf::ZIPS_COMPRESSION);
  write_exr_variant(corpus / "exr" / "float-piz.exr", Imf::FLOAT, Imf::PIZ_COMPRESSION);
  write_exr_variant(corpus / "exr" / "float-pxr24.exr", Imf::FLOAT, Imf::PXR24_COMPRESSION);
  write_exr_variant(corpus / "exr" / "half-b44.exr", Imf::HALF, Imf::B44_COMPRESSION);
  write_exr_variant(corpus / "exr" / "half-dwaa.exr", Imf::HALF, Imf::DWAA_COMPRESSION);
  write_exr_variant(corpus / "exr" / "uint-zip.exr", Imf::UINT, Imf::ZIP_COMPRESSION);
  write_exr_variant(corpus / "exr" / "two-channels.exr", Imf::FLOAT, Imf::ZIP_COMPRESSION, 2);
  write_exr_variant(corpus / "exr" / "subsampled.exr", Imf::FLOAT, Imf::NO_COMPRESSION, 1, 2);
  write_exr_variant(corpus / "exr" / "offset-window.exr", Imf::FLOAT, Imf::NO_COMPRESSION, 1, 1,
                    true);
  write_tiled_exr(corpus / "exr" / "tiled.exr");

  hcsl::write_png(corpus / "png" / "hcsl-gray8.png", ramp(5, 3), 8);
  hcsl::write_png(corpus / "png" / "hcsl-gray16.png", ramp(3, 5), 16);
  std::vector<std::uint8_t> rgb(4 * 2 * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<std::uint8_t>(i * 11);
  hcsl::write_png_rgb8(corpus / "png" / "hcsl-rgb8.png", 4, 2, rgb);

  hcsl::scene::DenseGrid a({4, 4, 4}), b({3, 2, 5});
  for (std::size_t i = 0; i < a.values.size(); ++i) a.values[i] = i % 2 ? 0.0f : 0.5f;
  for (std::size_t i = 0; i < b.values.size(); ++i) b.values[i] = static_cast<float>(i) / 8.0f;
  hcsl::scene::write_vdb(corpus / "vdb" / "hcsl-one-grid.vdb", {{"density", &a}}, 1.0);
  hcsl::scene::write_vdb(corpus / "vdb" / "hcsl-two-grids.vdb", {{"paper", &a}, {"ink", &b}}, 0.25);
  openvdb::initialize();
  auto ints = openvdb::Int32Grid::create(0);
  ints->setName("labels");
  ints->tree().setValue(openvdb::Coord(1, 2, 3), 5);
  write_grid_file(corpus / "vdb" / "int-grid.vdb", ints);
  auto tile = openvdb::FloatGrid::create(0.0f);
  tile->setName("density");
  tile->tree().addTile(1, openvdb::Coord(0), 1.0f, true);  // one active 8^3 tile
  write_grid_file(corpus / "vdb" / "active-tile.vdb", tile);
  auto plain = openvdb::FloatGrid::create(0.0f);
  plain->setName("density");
  plain->setTransform(openvdb::math::Transform::createLinearTransform(2.0));
  plain->tree().setValue(openvdb::Coord(2, 0, 1), 0.75f);
  write_grid_file(corpus / "vdb" / "no-hcsl-metadata.vdb", plain);
  std::printf("wrote the exr, png and vdb seeds into %s\n", corpus.c_str());
  return 0;
}
