// First file of the exact-integration program: doubles in every file after it
// (object_records.h's ExactObject included).
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#pragma OPENCL FP_CONTRACT OFF
