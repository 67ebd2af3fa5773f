#pragma once
// nvcc checks that a host-device function calls only host-device code.
// The helpers marked with DPM_HOST_DEVICE_CALLBACK are templates on a
// callback, which the host instantiates with host lambdas (the failure
// reports, the serial processor's kept predictions) and the kernels with
// device ones; the check is off for them, as Thrust does for its
// algorithms. Elsewhere the macro is empty.
#if defined(__CUDACC__) && !defined(__clang__)
#define DPM_HOST_DEVICE_CALLBACK _Pragma("nv_exec_check_disable")
#else
#define DPM_HOST_DEVICE_CALLBACK
#endif
