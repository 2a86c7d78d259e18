// What the EXR writers put in a header besides the channels, and how the
// readers get it back: the compression, OpenEXR's standard camera
// attributes (<tessera/image_output.h>'s ExrCamera) and string attributes.
#pragma once

#include <ImfCompression.h>
#include <ImfHeader.h>

#include <tessera/image_output.h>

namespace tessera {

Imf::Compression imfCompression(ExrCompression compression);
// Null for a compression the writers do not offer (b44, ...).
std::optional<ExrCompression> exrCompression(Imf::Compression compression);

// The attributes, and "tessera/version", into `header`.
void addExrAttributes(Imf::Header& header, const ExrAttributes& attributes);

// The camera (when the header has worldToCamera and worldToNDC) and every
// string attribute but the part's name and type, sorted by name.
ExrAttributes readExrAttributes(const Imf::Header& header);

// "tessera X.Y.Z": the version string attribute's value.
const char* tesseraVersionString();

}  // namespace tessera
