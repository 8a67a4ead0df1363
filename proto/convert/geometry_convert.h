// conelab.v1.StewartGeometry <-> conelab::StewartGeometry. Degrees become radians here and
// nowhere else on this edge; every field is validated with its name and range.
#pragma once

#include <string>

#include "conelab/v1/geometry.pb.h"
#include "core/common/status.h"
#include "core/kinematics/stewart_geometry.h"

namespace conelab {

// OK with a validated geometry, or INVALID_ARGUMENT naming the field (e.g.
// "symmetric.base_radius_m must be ... , got ...").
StatusOr<StewartGeometry> GeometryFromProto(const v1::StewartGeometry& message);

// The explicit-joints form of a geometry.
v1::StewartGeometry GeometryToProto(const StewartGeometry& geometry, const std::string& name);

// Reads a geometry file (JSON of conelab.v1.StewartGeometry) and validates it. Messages start
// with the file's path.
StatusOr<StewartGeometry> LoadGeometryFile(const std::string& path);

// FNV-1a 64 of the geometry's serialisation, 16 hex digits: one platform, one digest (a lab's
// provenance and a report name the platform by it).
std::string GeometryDigest(const v1::StewartGeometry& geometry);

}  // namespace conelab
