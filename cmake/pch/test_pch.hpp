// The precompiled header of the test executables (RadcalPrecompiledHeaders.cmake).
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "library_pch.hpp"
