// The one source file of a precompiled-header target (RadcalPrecompiledHeaders.cmake): a target
// needs a file to compile the header for.
