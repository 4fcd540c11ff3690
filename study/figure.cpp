#include "study/figure.hpp"

#include <array>
#include <string>
#include <utility>

#include "core/errors.hpp"

namespace hcsl::study {

namespace {
constexpr std::array<std::pair<Figure, std::string_view>, 10> kNames{{
    {Figure::kRelativeL2, "relative_l2"},
    {Figure::kPsnrDb, "psnr_db"},
    {Figure::kIou, "iou"},
    {Figure::kStructures, "structures"},
    {Figure::kAcquisitionSeconds, "acquisition_s"},
    {Figure::kTwinSeconds, "twin_seconds"},
    {Figure::kReconSeconds, "recon_seconds"},
    {Figure::kUnmixingError, "unmixing_error"},
    {Figure::kResponseCondition, "response_condition"},
    {Figure::kClassificationAccuracy, "classification_accuracy"},
}};
}  // namespace

std::string_view to_string(Figure figure) {
  for (const auto& [f, name] : kNames)
    if (f == figure) return name;
  return "?";
}

Figure figure_from_string(std::string_view text) {
  std::string known;
  for (const auto& [f, name] : kNames) {
    if (name == text) return f;
    known += (known.empty() ? "" : ", ") + std::string(name);
  }
  throw ValueError("unknown figure of merit '" + std::string(text) + "' (expected one of " + known +
                   ")");
}

bool scene_study_produces(Figure figure) {
  return figure != Figure::kClassificationAccuracy;
}

Better better_direction(std::string_view column) {
  const auto dot = column.rfind('.');
  const std::string_view last = dot == std::string_view::npos ? column : column.substr(dot + 1);
  if (last == "psnr_db" || last == "iou" || last == "fraction_recovered" ||
      last == "classification_accuracy")
    return Better::kHigher;
  if (last == "mass_ratio") return Better::kCloserToOne;
  return Better::kLower;
}

std::string_view to_string(Better better) {
  switch (better) {
    case Better::kLower:
      return "lower";
    case Better::kHigher:
      return "higher";
    case Better::kCloserToOne:
      return "closer_to_one";
  }
  return "?";
}

}  // namespace hcsl::study
