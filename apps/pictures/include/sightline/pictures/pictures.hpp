#pragma once
/// @file
/// The evaluation's pictures, all of them: images and PNG files (image.hpp), bitmap text
/// (text.hpp), frames seen from the sensor (view.hpp), contact sheets of frames
/// (contact_sheet.hpp) and the top-down plot as SVG (top_down.hpp).
///
/// Raster pictures are drawn by a small hand-written rasteriser (lines with thickness, dots, a
/// 5x7 bitmap font); frames are ray-cast with geometry::RayCaster; libpng only encodes and
/// decodes. Output is deterministic: the same input gives the same pixels and bytes.

#include "sightline/pictures/contact_sheet.hpp"
#include "sightline/pictures/image.hpp"
#include "sightline/pictures/text.hpp"
#include "sightline/pictures/top_down.hpp"
#include "sightline/pictures/view.hpp"
