#include "coordinator/svg_png.h"

#include <cairo-pdf.h>
#include <librsvg/rsvg.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "base/file.h"

namespace uavfarm::coordinator {
namespace {

// Owners for the C objects, so every early return releases what was made.
struct GObjectUnref {
  void operator()(void* p) const { g_object_unref(p); }
};
struct SurfaceDestroy {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct CairoDestroy {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
struct ErrorFree {
  void operator()(GError* e) const { g_error_free(e); }
};

constexpr double kPngScale = 2;

std::string Message(GError* error) {
  std::unique_ptr<GError, ErrorFree> owned(error);
  return owned ? owned->message : "unknown error";
}

// A parsed SVG document and its size in CSS pixels at 96 dpi (rsvg-convert's default).
struct ParsedSvg {
  std::unique_ptr<RsvgHandle, GObjectUnref> handle;
  double width = 0;
  double height = 0;
};

absl::StatusOr<ParsedSvg> ParseSvg(absl::string_view svg, const std::string& path) {
  GError* error = nullptr;
  ParsedSvg parsed;
  parsed.handle.reset(rsvg_handle_new_from_data(reinterpret_cast<const guint8*>(svg.data()),
                                                svg.size(), &error));
  if (!parsed.handle) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": the SVG does not parse: ", Message(error)));
  }
  rsvg_handle_set_dpi(parsed.handle.get(), 96);
  if (!rsvg_handle_get_intrinsic_size_in_pixels(parsed.handle.get(), &parsed.width,
                                                &parsed.height) ||
      !(parsed.width >= 1 && parsed.height >= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": the SVG has no width and height in pixels"));
  }
  return parsed;
}

absl::Status Draw(ParsedSvg& parsed, cairo_t* cr, const std::string& path) {
  GError* error = nullptr;
  const RsvgRectangle viewport = {0, 0, parsed.width, parsed.height};
  if (!rsvg_handle_render_document(parsed.handle.get(), cr, &viewport, &error)) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": the SVG does not render: ", Message(error)));
  }
  return absl::OkStatus();
}

// cairo's write callback: appends to the std::string behind `closure`, so the whole figure is
// in memory and lands in its file atomically.
cairo_status_t AppendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

absl::Status RenderSvgToPng(absl::string_view svg, const std::string& png_path) {
  absl::StatusOr<ParsedSvg> parsed = ParseSvg(svg, png_path);
  if (!parsed.ok()) return parsed.status();
  const double width = parsed->width;
  const double height = parsed->height;
  // Twice the document's size, so the figure stays sharp on a high-density screen or a slide.
  std::unique_ptr<cairo_surface_t, SurfaceDestroy> surface(cairo_image_surface_create(
      CAIRO_FORMAT_ARGB32, static_cast<int>(std::ceil(width * kPngScale)),
      static_cast<int>(std::ceil(height * kPngScale))));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
    return absl::InvalidArgumentError(absl::StrCat(png_path, ": no canvas for an SVG of ", width,
                                                   " x ", height, " pixels"));
  }
  std::unique_ptr<cairo_t, CairoDestroy> cr(cairo_create(surface.get()));
  cairo_scale(cr.get(), kPngScale, kPngScale);
  if (absl::Status s = Draw(*parsed, cr.get(), png_path); !s.ok()) return s;
  cr.reset();
  std::string png;
  if (cairo_surface_write_to_png_stream(surface.get(), &AppendToString, &png) !=
      CAIRO_STATUS_SUCCESS) {
    return absl::DataLossError(absl::StrCat(png_path, ": cannot write the PNG"));
  }
  return base::WriteFileAtomically(png_path, png);
}

absl::Status RenderSvgToPdf(absl::string_view svg, const std::string& pdf_path) {
  absl::StatusOr<ParsedSvg> parsed = ParseSvg(svg, pdf_path);
  if (!parsed.ok()) return parsed.status();
  // A CSS pixel is 1/96 in, a PDF point 1/72 in: the page is the figure's printed size.
  constexpr double kPointsPerPixel = 72.0 / 96.0;
  std::string pdf;
  std::unique_ptr<cairo_surface_t, SurfaceDestroy> surface(
      cairo_pdf_surface_create_for_stream(&AppendToString, &pdf, parsed->width * kPointsPerPixel,
                                          parsed->height * kPointsPerPixel));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
    return absl::DataLossError(absl::StrCat(pdf_path, ": cannot write the PDF"));
  }
  // No creation date: the same SVG gives the same PDF bytes (cairo writes no other clock or id).
  cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_CREATE_DATE, "");
  std::unique_ptr<cairo_t, CairoDestroy> cr(cairo_create(surface.get()));
  cairo_scale(cr.get(), kPointsPerPixel, kPointsPerPixel);
  absl::Status drawn = Draw(*parsed, cr.get(), pdf_path);
  cr.reset();
  cairo_surface_finish(surface.get());
  const bool written = cairo_surface_status(surface.get()) == CAIRO_STATUS_SUCCESS;
  surface.reset();
  if (!drawn.ok()) return drawn;
  if (!written) return absl::DataLossError(absl::StrCat(pdf_path, ": cannot write the PDF"));
  return base::WriteFileAtomically(pdf_path, pdf);
}

std::vector<absl::Status> RenderFigureCopies(
    const std::vector<std::pair<absl::string_view, std::string>>& figures) {
  std::vector<absl::Status> statuses(figures.size());
  std::atomic<size_t> next{0};
  auto render = [&] {
    for (size_t i = next++; i < figures.size(); i = next++) {
      statuses[i] = RenderSvgToPng(figures[i].first, figures[i].second + ".png");
      absl::Status pdf = RenderSvgToPdf(figures[i].first, figures[i].second + ".pdf");
      if (statuses[i].ok()) statuses[i] = pdf;
    }
  };
  const size_t threads =
      std::min<size_t>(figures.size(), std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (size_t t = 1; t < threads; ++t) pool.emplace_back(render);
  render();
  for (std::thread& t : pool) t.join();
  return statuses;
}

}  // namespace uavfarm::coordinator
