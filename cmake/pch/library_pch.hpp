// The precompiled header of the radcal libraries (RadcalPrecompiledHeaders.cmake). Only headers
// that depend on no macro a radcal target defines differently belong here.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
