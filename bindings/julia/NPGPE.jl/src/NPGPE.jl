"""
    NPGPE

Julia binding of libnpgpe (Newton policy gradients with parameter
exploration) through `ccall`. The search distribution N(μ, diag(σ²)) lives in
an [`Optimizer`](@ref) that owns the C handle; the host drives it with
[`ask!`](@ref), [`tell!`](@ref) and [`step!`](@ref), or hands the whole loop
over with [`optimize!`](@ref) / [`run!`](@ref).

libnpgpe MAXIMIZES the returns told; `Optimizer(...; minimize=true)` takes
costs instead (every value in and out is negated at the boundary).

The library is `libnpgpe.so.1` found by the dynamic loader, or the file named
by `ENV["NPGPE_LIBRARY"]` when the package is loaded.

Every `ccall` below is checked against `include/npgpe.h` by
`bindings/julia/check_ccalls.py` (run by `meson test`): keep them in the
plain form `ccall((:name, libnpgpe), Ret, (Args...,), args...)`.
"""
module NPGPE

using Libdl
import Statistics: mean

export Optimizer, NPGPEError, ask!, tell!, step!, ask_batch!, tell_batch!, discard_batch!,
       optimize!, mean, sigma, gradient, hessian, baselines, hessian_modified, step_flags,
       step_length, iteration, dim, batch_size, pending, asks_left, last_error, checkpoint,
       validate_checkpoint, library_version, hessian_sample_bound,
       PGPEMethod, PGPE, NATURAL, NEWTON, Baseline, BASELINE_NONE, BASELINE_OPTIMAL,
       Estimator, ESTIMATOR_SCORE, ESTIMATOR_REGRESSION,
       StepControl, STEP_UNIT, STEP_LINE_SEARCH, STEP_TRUST_REGION, Status,
       Safeguard, SAFEGUARD_NOISE, SAFEGUARD_PAPER, gradient_stderr, hessian_stderr,
       recommended, noise_estimate, set_sample_reuse!, set_adaptive_sampling!, set_step_work!,
       set_sigma_shape!, average_mean,
       StopReason, STOP_NONE, STOP_MAX_EVALUATIONS, STOP_TARGET, STOP_XTOL, STOP_NO_PROGRESS,
       should_stop, evaluations, best, bounds, run!, set_max_evaluations!, set_target_return!,
       set_xtol!, set_no_progress_iterations!, set_bounds!, max_evaluations, target_return,
       xtol, no_progress_iterations, Option, set_option!, get_option, option_info,
       OPTION_STEP_SIZE, OPTION_GRADIENT_BASELINE, OPTION_HESSIAN_BASELINE, OPTION_DOUBLE_SAMPLING,
       OPTION_ANTITHETIC, OPTION_MAX_PENDING, OPTION_EIGEN_FLOOR, OPTION_ESTIMATOR, OPTION_STEP_CONTROL,
       OPTION_SIGMA_ADAPTATION, OPTION_CANDIDATE_EVALUATIONS, OPTION_SAFEGUARD, OPTION_BASELINE_SPLIT,
       OPTION_SAMPLE_REUSE, OPTION_ADAPTIVE_SAMPLING, OPTION_STEP_WORK, OPTION_SIGMA_SHAPE

const ABI_MAJOR = 1
# The SONAME: ABI 1 whatever the release. When NPGPE_LIBRARY names a file,
# __init__ loads it first and the loader then resolves this name to it.
const libnpgpe = Sys.isapple() ? "libnpgpe.1.dylib" : Sys.iswindows() ? "libnpgpe-1.dll" :
                 "libnpgpe.so.1"

# ---- enums of npgpe.h (values are the ABI's; never renumbered) ----------------

@enum Status::Cint begin
    OK = 0
    EINVAL = -1
    ESTATE = -2
    ENOMEM = -3
    ENUMERIC = -4
    EUNKNOWN_ID = -5
    ECORRUPT = -6
    EINTERNAL = -99
end
# npgpe_method (not `Method`, which Base exports)
@enum PGPEMethod::Cint PGPE = 0 NATURAL = 1 NEWTON = 2
@enum Baseline::Cint BASELINE_NONE = 0 BASELINE_OPTIMAL = 1
@enum Estimator::Cint ESTIMATOR_SCORE = 0 ESTIMATOR_REGRESSION = 1
@enum StepControl::Cint STEP_UNIT = 0 STEP_LINE_SEARCH = 1 STEP_TRUST_REGION = 2
@enum Safeguard::Cint SAFEGUARD_NOISE = 0 SAFEGUARD_PAPER = 1
@enum Option::Cint begin
    OPTION_STEP_SIZE = 0
    OPTION_GRADIENT_BASELINE = 1
    OPTION_HESSIAN_BASELINE = 2
    OPTION_DOUBLE_SAMPLING = 3
    OPTION_ANTITHETIC = 4
    OPTION_MAX_PENDING = 5
    OPTION_EIGEN_FLOOR = 6
    OPTION_ESTIMATOR = 7
    OPTION_STEP_CONTROL = 8
    OPTION_SIGMA_ADAPTATION = 9
    OPTION_CANDIDATE_EVALUATIONS = 10
    OPTION_SAFEGUARD = 11
    OPTION_BASELINE_SPLIT = 12
    OPTION_SAMPLE_REUSE = 13
    OPTION_ADAPTIVE_SAMPLING = 14
    OPTION_STEP_WORK = 15
    OPTION_SIGMA_SHAPE = 16
end
@enum StopReason::Cint begin
    STOP_NONE = 0
    STOP_MAX_EVALUATIONS = 1
    STOP_TARGET = 2
    STOP_XTOL = 3
    STOP_NO_PROGRESS = 4
end

# NPGPE_FLAG_* bits of step_flags
const FLAG_HESSIAN_MODIFIED = Cuint(1)
const FLAG_SCORE_FALLBACK = Cuint(2)
const FLAG_STEP_SHORTENED = Cuint(4)
const FLAG_STEP_EXTENDED = Cuint(8)
const FLAG_STEP_REJECTED = Cuint(16)
const FLAG_NOISE_LIMITED = Cuint(32)
const FLAG_NO_INFORMATION = Cuint(64)
const FLAG_MOVED_TO_BEST = Cuint(128)

function __init__()
    path = get(ENV, "NPGPE_LIBRARY", "")
    isempty(path) || Libdl.dlopen(path, Libdl.RTLD_LAZY | Libdl.RTLD_GLOBAL)
    v = library_version()
    v.major == ABI_MAJOR ||
        error("libnpgpe $(v) is loaded; NPGPE.jl needs $(ABI_MAJOR).x")
end

# ---- errors ---------------------------------------------------------------------

"""
    NPGPEError(code, message, func)

A libnpgpe call failed: `code` is the C status (`Status(code)` when known),
`message` the handle's `npgpe_last_error` (or the status text), `func` the C
function.
"""
struct NPGPEError <: Exception
    code::Cint
    message::String
    func::Symbol
end

function status_string(code::Integer)
    unsafe_string(ccall((:npgpe_status_string, libnpgpe), Cstring, (Cint,), code))
end

function Base.showerror(io::IO, e::NPGPEError)
    name = e.code in Integer.(instances(Status)) ? string(Status(e.code)) : string(e.code)
    print(io, "NPGPEError: ", e.func, ": ", e.message, " (", name, ")")
end

"""
    library_version() -> VersionNumber

The version of the loaded libnpgpe (`npgpe_version`).
"""
function library_version()
    major, minor, patch = Ref{Cint}(0), Ref{Cint}(0), Ref{Cint}(0)
    ccall((:npgpe_version, libnpgpe), Cvoid, (Ref{Cint}, Ref{Cint}, Ref{Cint}),
          major, minor, patch)
    VersionNumber(major[], minor[], patch[])
end

version_string() = unsafe_string(ccall((:npgpe_version_string, libnpgpe), Cstring, ()))

# ---- the optimizer ------------------------------------------------------------

"""
    Optimizer(mean0, sigma, batch_size; method=NEWTON, seed=0, options...)
    Optimizer(f, mean0, sigma, batch_size; ...)   # do-block: closed afterwards
    Optimizer(blob::Vector{UInt8})                # from checkpoint(opt)

Owns an `npgpe *` handle, released by `close(opt)` or the finalizer.
Options (before the first ask of a batch): `step_size`, `gradient_baseline`,
`hessian_baseline`, `double_sampling`, `antithetic`, `max_pending`,
`eigen_floor`, `estimator`, `step_control`, `candidate_evaluations`,
`sigma_adaptation`, `sigma_shape`, `safeguard`, `baseline_split`, and the stop criteria and bounds `max_evaluations`,
`target_return`, `xtol`, `no_progress_iterations`, `bounds` (a pair
`(lower, upper)`); each is also a `set_<name>!(opt, value)` function.
With `minimize=true` the values told (and `best`, `target_return`) are costs.
A refused create throws an `NPGPEError` whose message names the argument.
"""
mutable struct Optimizer
    ptr::Ptr{Cvoid}
    dim::Int
    sign::Float64 # -1 under minimize: returns are negated costs

    function Optimizer(ptr::Ptr{Cvoid}; minimize::Bool=false)
        ptr == C_NULL && throw(ArgumentError("NULL npgpe handle"))
        opt = new(ptr, Int(ccall((:npgpe_dim, libnpgpe), Csize_t, (Ptr{Cvoid},), ptr)),
                  minimize ? -1.0 : 1.0)
        finalizer(close, opt)
    end
end

"""Why a create function refused: the message of its validate twin, given the
create's arguments but `out` (`npgpe_validate_create` and the like)."""
function refusal(validate::Function)
    msg = zeros(UInt8, 512)
    GC.@preserve msg begin
        validate(pointer(msg), length(msg))
        unsafe_string(pointer(msg))
    end
end

function Optimizer(mean0::AbstractVector{<:Real}, sigma::AbstractVector{<:Real},
                   batch_size::Integer; method::PGPEMethod=NEWTON, seed::Integer=0,
                   minimize::Bool=false, options...)
    length(mean0) == length(sigma) ||
        throw(DimensionMismatch("mean0 has $(length(mean0)) values, sigma $(length(sigma))"))
    out = Ref{Ptr{Cvoid}}(C_NULL)
    m, s0 = Vector{Cdouble}(mean0), Vector{Cdouble}(sigma)
    s = ccall((:npgpe_create, libnpgpe), Cint,
              (Ref{Ptr{Cvoid}}, Cint, Csize_t, Ptr{Cdouble}, Ptr{Cdouble}, Csize_t, UInt64),
              out, Cint(method), length(m), m, s0, batch_size, UInt64(seed))
    if s != 0
        why = refusal((buf, cap) -> ccall((:npgpe_validate_create, libnpgpe), Cint,
                                          (Cint, Csize_t, Ptr{Cdouble}, Ptr{Cdouble}, Csize_t,
                                           UInt64, Ptr{UInt8}, Csize_t),
                                          Cint(method), length(m), m, s0, batch_size,
                                          UInt64(seed), buf, cap))
        throw(NPGPEError(s, isempty(why) ? status_string(s) : why, :npgpe_create))
    end
    configured(Optimizer(out[]; minimize=minimize), options)
end

# Applies keyword options to a new handle, closing it if one is refused.
function configured(opt::Optimizer, options)
    try
        for (name, value) in options
            setter = get(SETTERS, name, nothing)
            setter === nothing && throw(ArgumentError("unknown option $(name)"))
            setter(opt, value)
        end
    catch
        close(opt)
        rethrow()
    end
    opt
end

"""
    recommended(mean0, sigma; seed=0, minimize=false, options...) -> Optimizer

Newton PGPE with the library's recommended options and a batch size it chooses
(`npgpe_create_recommended`): for black-box objectives, deterministic or noisy,
up to dim ≈ 20.
"""
function recommended(mean0::AbstractVector{<:Real}, sigma::AbstractVector{<:Real};
                     seed::Integer=0, minimize::Bool=false, options...)
    length(mean0) == length(sigma) ||
        throw(DimensionMismatch("mean0 has $(length(mean0)) values, sigma $(length(sigma))"))
    out = Ref{Ptr{Cvoid}}(C_NULL)
    m, s0 = Vector{Cdouble}(mean0), Vector{Cdouble}(sigma)
    s = ccall((:npgpe_create_recommended, libnpgpe), Cint,
              (Ref{Ptr{Cvoid}}, Csize_t, Ptr{Cdouble}, Ptr{Cdouble}, UInt64),
              out, length(m), m, s0, UInt64(seed))
    if s != 0
        why = refusal((buf, cap) -> ccall((:npgpe_validate_create_recommended, libnpgpe), Cint,
                                          (Csize_t, Ptr{Cdouble}, Ptr{Cdouble}, UInt64, Ptr{UInt8},
                                           Csize_t), length(m), m, s0, UInt64(seed), buf, cap))
        throw(NPGPEError(s, isempty(why) ? status_string(s) : why, :npgpe_create_recommended))
    end
    configured(Optimizer(out[]; minimize=minimize), options)
end

function Optimizer(f::Function, args...; kwargs...)
    opt = Optimizer(args...; kwargs...)
    try
        f(opt)
    finally
        close(opt)
    end
end

function Optimizer(blob::AbstractVector{UInt8}; minimize::Bool=false)
    data = Vector{UInt8}(blob)
    out = Ref{Ptr{Cvoid}}(C_NULL)
    s = ccall((:npgpe_load, libnpgpe), Cint, (Ref{Ptr{Cvoid}}, Ptr{Cvoid}, Csize_t),
              out, data, length(data))
    s == 0 || throw(NPGPEError(s, checkpoint_problem(data), :npgpe_load))
    Optimizer(out[]; minimize=minimize)
end

"""Releases the handle; further calls throw. Safe to call twice."""
function Base.close(opt::Optimizer)
    if opt.ptr != C_NULL
        ccall((:npgpe_destroy, libnpgpe), Cvoid, (Ptr{Cvoid},), opt.ptr)
        opt.ptr = C_NULL
    end
    nothing
end

Base.isopen(opt::Optimizer) = opt.ptr != C_NULL

# Passing `opt` where a ccall wants Ptr{Cvoid} keeps it alive for the call.
function Base.unsafe_convert(::Type{Ptr{Cvoid}}, opt::Optimizer)
    opt.ptr == C_NULL && throw(NPGPEError(Cint(ESTATE), "the optimizer is closed", :closed))
    opt.ptr
end

"""The message of the handle's last failure (`npgpe_last_error`), "" after a success."""
function last_error(opt::Optimizer)
    GC.@preserve opt begin # the text is the handle's, valid while it lives
        p = ccall((:npgpe_last_error, libnpgpe), Cstring, (Ptr{Cvoid},), opt)
        unsafe_string(p)
    end
end

function check(opt::Optimizer, s::Cint, func::Symbol)
    s == 0 || throw(NPGPEError(s, last_error(opt), func))
    nothing
end

# ---- options ------------------------------------------------------------------

set_step_size!(opt::Optimizer, alpha::Real) = check(opt,
    ccall((:npgpe_set_step_size, libnpgpe), Cint, (Ptr{Cvoid}, Cdouble), opt, alpha),
    :npgpe_set_step_size)
set_gradient_baseline!(opt::Optimizer, b::Baseline) = check(opt,
    ccall((:npgpe_set_gradient_baseline, libnpgpe), Cint, (Ptr{Cvoid}, Cint), opt, Cint(b)),
    :npgpe_set_gradient_baseline)
set_hessian_baseline!(opt::Optimizer, b::Baseline) = check(opt,
    ccall((:npgpe_set_hessian_baseline, libnpgpe), Cint, (Ptr{Cvoid}, Cint), opt, Cint(b)),
    :npgpe_set_hessian_baseline)
set_double_sampling!(opt::Optimizer, on::Bool) = check(opt,
    ccall((:npgpe_set_double_sampling, libnpgpe), Cint, (Ptr{Cvoid}, Cint), opt, on),
    :npgpe_set_double_sampling)
set_antithetic!(opt::Optimizer, on::Bool) = check(opt,
    ccall((:npgpe_set_antithetic, libnpgpe), Cint, (Ptr{Cvoid}, Cint), opt, on),
    :npgpe_set_antithetic)
set_max_pending!(opt::Optimizer, n::Integer) = check(opt,
    ccall((:npgpe_set_max_pending, libnpgpe), Cint, (Ptr{Cvoid}, Csize_t), opt, n),
    :npgpe_set_max_pending)
set_eigen_floor!(opt::Optimizer, delta_rel::Real) = check(opt,
    ccall((:npgpe_set_eigen_floor, libnpgpe), Cint, (Ptr{Cvoid}, Cdouble), opt, delta_rel),
    :npgpe_set_eigen_floor)
set_estimator!(opt::Optimizer, e::Estimator) = check(opt,
    ccall((:npgpe_set_estimator, libnpgpe), Cint, (Ptr{Cvoid}, Cint), opt, Cint(e)),
    :npgpe_set_estimator)
set_step_control!(opt::Optimizer, c::StepControl) = check(opt,
    ccall((:npgpe_set_step_control, libnpgpe), Cint, (Ptr{Cvoid}, Cint), opt, Cint(c)),
    :npgpe_set_step_control)
set_candidate_evaluations!(opt::Optimizer, m::Integer) = check(opt,
    ccall((:npgpe_set_candidate_evaluations, libnpgpe), Cint, (Ptr{Cvoid}, Csize_t), opt, m),
    :npgpe_set_candidate_evaluations)
set_sigma_adaptation!(opt::Optimizer, on::Bool) = check(opt,
    ccall((:npgpe_set_sigma_adaptation, libnpgpe), Cint, (Ptr{Cvoid}, Cint), opt, on),
    :npgpe_set_sigma_adaptation)
set_sigma_shape!(opt::Optimizer, on::Bool) = check(opt,
    ccall((:npgpe_set_sigma_shape, libnpgpe), Cint, (Ptr{Cvoid}, Cint), opt, on),
    :npgpe_set_sigma_shape)
set_safeguard!(opt::Optimizer, s::Safeguard) = check(opt,
    ccall((:npgpe_set_safeguard, libnpgpe), Cint, (Ptr{Cvoid}, Cint), opt, Cint(s)),
    :npgpe_set_safeguard)
set_baseline_split!(opt::Optimizer, on::Bool) = check(opt,
    ccall((:npgpe_set_baseline_split, libnpgpe), Cint, (Ptr{Cvoid}, Cint), opt, on),
    :npgpe_set_baseline_split)
set_sample_reuse!(opt::Optimizer, m::Integer) = check(opt,
    ccall((:npgpe_set_sample_reuse, libnpgpe), Cint, (Ptr{Cvoid}, Csize_t), opt, m),
    :npgpe_set_sample_reuse)
set_adaptive_sampling!(opt::Optimizer, on::Bool) = check(opt,
    ccall((:npgpe_set_adaptive_sampling, libnpgpe), Cint, (Ptr{Cvoid}, Cint), opt, on),
    :npgpe_set_adaptive_sampling)
set_step_work!(opt::Optimizer, madds::Integer) = check(opt,
    ccall((:npgpe_set_step_work, libnpgpe), Cint, (Ptr{Cvoid}, Csize_t), opt, madds),
    :npgpe_set_step_work)
"""Sets an [`Option`](@ref) to a number (a flag 0 or 1, an enumeration its value)."""
set_option!(opt::Optimizer, o::Option, value::Real) = check(opt,
    ccall((:npgpe_set_option, libnpgpe), Cint, (Ptr{Cvoid}, Cint, Cdouble), opt, Cint(o), value),
    :npgpe_set_option)
"""The current value of an [`Option`](@ref)."""
function get_option(opt::Optimizer, o::Option)
    v = Ref{Cdouble}(0)
    check(opt, ccall((:npgpe_get_option, libnpgpe), Cint, (Ptr{Cvoid}, Cint, Ref{Cdouble}), opt, Cint(o), v),
          :npgpe_get_option)
    v[]
end
"""`(name, lower, upper, default, applies)` of an [`Option`](@ref) for handles of `method`."""
function option_info(o::Option, method::PGPEMethod=NEWTON)
    name = Ref{Ptr{Cchar}}(C_NULL)
    lo, hi, def = Ref{Cdouble}(0), Ref{Cdouble}(0), Ref{Cdouble}(0)
    applies = Ref{Cint}(0)
    s = ccall((:npgpe_option_info, libnpgpe), Cint,
              (Cint, Cint, Ref{Ptr{Cchar}}, Ref{Cdouble}, Ref{Cdouble}, Ref{Cdouble}, Ref{Cint}),
              Cint(o), Cint(method), name, lo, hi, def, applies)
    s == 0 || throw(NPGPEError(s, "unknown option or method", :npgpe_option_info))
    (unsafe_string(name[]), lo[], hi[], def[], applies[] != 0)
end
"""The standard deviation of the return noise estimated so far (regression fits)."""
function noise_estimate(opt::Optimizer)
    sd = Ref{Cdouble}(0)
    check(opt, ccall((:npgpe_get_noise_estimate, libnpgpe), Cint, (Ptr{Cvoid}, Ref{Cdouble}), opt, sd),
          :npgpe_get_noise_estimate)
    sd[]
end

const SETTERS = Dict{Symbol,Function}(
    :step_size => set_step_size!, :gradient_baseline => set_gradient_baseline!,
    :hessian_baseline => set_hessian_baseline!, :double_sampling => set_double_sampling!,
    :antithetic => set_antithetic!, :max_pending => set_max_pending!,
    :eigen_floor => set_eigen_floor!, :estimator => set_estimator!,
    :step_control => set_step_control!, :candidate_evaluations => set_candidate_evaluations!,
    :sigma_adaptation => set_sigma_adaptation!, :sigma_shape => set_sigma_shape!,
    :safeguard => set_safeguard!,
    :baseline_split => set_baseline_split!, :sample_reuse => set_sample_reuse!,
    :adaptive_sampling => set_adaptive_sampling!, :step_work => set_step_work!,
    :max_evaluations => (o, v) -> set_max_evaluations!(o, v),
    :target_return => (o, v) -> set_target_return!(o, v),
    :xtol => (o, v) -> set_xtol!(o, v),
    :no_progress_iterations => (o, v) -> set_no_progress_iterations!(o, v),
    :bounds => (o, v) -> set_bounds!(o, v...))

# ---- stop criteria, best so far, bounds ---------------------------------------

"""At most `n` returns told (0: no limit); `asks_left` never passes it."""
set_max_evaluations!(opt::Optimizer, n::Integer) = check(opt,
    ccall((:npgpe_set_max_evaluations, libnpgpe), Cint, (Ptr{Cvoid}, UInt64), opt, n),
    :npgpe_set_max_evaluations)
"""Stop once a told value reaches `target` (a cost at or below it under minimize)."""
set_target_return!(opt::Optimizer, target::Real) = check(opt,
    ccall((:npgpe_set_target_return, libnpgpe), Cint, (Ptr{Cvoid}, Cdouble), opt,
          opt.sign * target), :npgpe_set_target_return)
"""Stop once the last accepted step is below `tol` σ in every coordinate (0: off)."""
set_xtol!(opt::Optimizer, tol::Real) = check(opt,
    ccall((:npgpe_set_xtol, libnpgpe), Cint, (Ptr{Cvoid}, Cdouble), opt, tol), :npgpe_set_xtol)
"""Stop after `n` iterations without a new best (default 20, 100 for a recommended handle, 0: off)."""
set_no_progress_iterations!(opt::Optimizer, n::Integer) = check(opt,
    ccall((:npgpe_set_no_progress_iterations, libnpgpe), Cint, (Ptr{Cvoid}, Csize_t), opt, n),
    :npgpe_set_no_progress_iterations)

"""
    set_bounds!(opt, lower, upper)

Box bounds, each `nothing`, a number or `dim` numbers (±Inf allowed); every θ
asked lies in the box (see npgpe_set_bounds).
"""
function set_bounds!(opt::Optimizer, lower, upper)
    side(v, name) = v === nothing ? nothing : v isa Real ? fill(Cdouble(v), opt.dim) :
        length(v) == opt.dim ? Vector{Cdouble}(v) :
        throw(DimensionMismatch("$(name) has $(length(v)) values, the optimizer $(opt.dim)"))
    lo, hi = side(lower, "lower"), side(upper, "upper")
    check(opt, ccall((:npgpe_set_bounds, libnpgpe), Cint, (Ptr{Cvoid}, Ptr{Cdouble}, Ptr{Cdouble}),
                     opt, lo === nothing ? C_NULL : lo, hi === nothing ? C_NULL : hi),
          :npgpe_set_bounds)
end

"""(lower, upper) of the box, ±Inf where unbounded."""
function bounds(opt::Optimizer)
    lo, hi = Vector{Cdouble}(undef, opt.dim), Vector{Cdouble}(undef, opt.dim)
    check(opt, ccall((:npgpe_get_bounds, libnpgpe), Cint, (Ptr{Cvoid}, Ptr{Cdouble}, Ptr{Cdouble}),
                     opt, lo, hi), :npgpe_get_bounds)
    (lo, hi)
end

function max_evaluations(opt::Optimizer)
    n = Ref{UInt64}(0)
    check(opt, ccall((:npgpe_get_max_evaluations, libnpgpe), Cint, (Ptr{Cvoid}, Ref{UInt64}),
                     opt, n), :npgpe_get_max_evaluations)
    Int(n[])
end
function target_return(opt::Optimizer)
    t = Ref{Cdouble}(0)
    check(opt, ccall((:npgpe_get_target_return, libnpgpe), Cint, (Ptr{Cvoid}, Ref{Cdouble}),
                     opt, t), :npgpe_get_target_return)
    opt.sign * t[]
end
function xtol(opt::Optimizer)
    t = Ref{Cdouble}(0)
    check(opt, ccall((:npgpe_get_xtol, libnpgpe), Cint, (Ptr{Cvoid}, Ref{Cdouble}), opt, t),
          :npgpe_get_xtol)
    t[]
end
function no_progress_iterations(opt::Optimizer)
    n = Ref{Csize_t}(0)
    check(opt, ccall((:npgpe_get_no_progress_iterations, libnpgpe), Cint,
                     (Ptr{Cvoid}, Ref{Csize_t}), opt, n), :npgpe_get_no_progress_iterations)
    Int(n[])
end

"""The `StopReason` that ends the run (`STOP_NONE`: go on); valid between asks too."""
should_stop(opt::Optimizer) =
    StopReason(ccall((:npgpe_should_stop, libnpgpe), Cint, (Ptr{Cvoid},), opt))

stop_reason_string(r::StopReason) =
    unsafe_string(ccall((:npgpe_stop_reason_string, libnpgpe), Cstring, (Cint,), Cint(r)))

"""Returns told over the optimizer's life (what `max_evaluations` counts)."""
evaluations(opt::Optimizer) =
    Int(ccall((:npgpe_evaluations, libnpgpe), UInt64, (Ptr{Cvoid},), opt))

"""(theta, value): the best value told so far (a cost under minimize) and its θ."""
function best(opt::Optimizer)
    theta, r = Vector{Cdouble}(undef, opt.dim), Ref{Cdouble}(0)
    check(opt, ccall((:npgpe_get_best, libnpgpe), Cint, (Ptr{Cvoid}, Ptr{Cdouble}, Ref{Cdouble}),
                     opt, theta, r), :npgpe_get_best)
    (theta, opt.sign * r[])
end

# ---- ask / tell ---------------------------------------------------------------

"""
    ask!(opt) -> (theta::Vector{Float64}, id::UInt64)

Draws a sample θ ~ N(μ, Σ) and its id.
"""
function ask!(opt::Optimizer)
    theta = Vector{Cdouble}(undef, opt.dim)
    id = Ref{UInt64}(0)
    check(opt, ccall((:npgpe_sample, libnpgpe), Cint, (Ptr{Cvoid}, Ptr{Cdouble}, Ref{UInt64}),
                     opt, theta, id), :npgpe_sample)
    theta, id[]
end

"""
    tell!(opt, id, ret)

Reports the return of sample `id`, in any order.
"""
function tell!(opt::Optimizer, id::Integer, ret::Real)
    ret = opt.sign * ret # a cost under minimize; libnpgpe maximizes
    check(opt, ccall((:npgpe_report_return, libnpgpe), Cint,
                     (Ptr{Cvoid}, UInt64, Cdouble), opt, id, ret), :npgpe_report_return)
end

"""
    ask_batch!(opt, k) -> (thetas::Matrix{Float64} (dim × k), ids::Vector{UInt64})

`k` samples at once, sample `j` in column `j`.
"""
function ask_batch!(opt::Optimizer, k::Integer)
    thetas = Matrix{Cdouble}(undef, opt.dim, k)
    ids = Vector{UInt64}(undef, k)
    check(opt, ccall((:npgpe_sample_batch, libnpgpe), Cint,
                     (Ptr{Cvoid}, Csize_t, Ptr{Cdouble}, Ptr{UInt64}), opt, k, thetas, ids),
          :npgpe_sample_batch)
    thetas, ids
end

"""
    tell_batch!(opt, ids, returns)

Reports many returns at once, all or nothing.
"""
function tell_batch!(opt::Optimizer, ids::AbstractVector{<:Integer},
                     returns::AbstractVector{<:Real})
    length(ids) == length(returns) || throw(DimensionMismatch("ids and returns differ in length"))
    check(opt, ccall((:npgpe_report_batch, libnpgpe), Cint,
                     (Ptr{Cvoid}, Csize_t, Ptr{UInt64}, Ptr{Cdouble}), opt, length(ids),
                     Vector{UInt64}(ids), opt.sign .* Vector{Cdouble}(returns)),
          :npgpe_report_batch)
end

"""
    step!(opt)

Consumes the batch and moves μ (or, under step control, enters the next phase).
"""
step!(opt::Optimizer) =
    check(opt, ccall((:npgpe_step, libnpgpe), Cint, (Ptr{Cvoid},), opt), :npgpe_step)

discard_batch!(opt::Optimizer) =
    check(opt, ccall((:npgpe_discard_batch, libnpgpe), Cint, (Ptr{Cvoid},), opt),
          :npgpe_discard_batch)

asks_left(opt::Optimizer) = Int(ccall((:npgpe_asks_left, libnpgpe), Csize_t, (Ptr{Cvoid},), opt))

"""
    optimize!(f, opt, iterations=nothing) -> mean(opt)

The ask!/tell!/step! loop on `f(theta)::Real` (a cost under minimize) until
`iterations` more iterations are complete, as `iteration(opt)` counts them (a
line search or trust region takes several steps per iteration), or
`should_stop(opt)` gives a reason; with `nothing`, only the stop criteria end it.
"""
function optimize!(f, opt::Optimizer, iterations::Union{Integer,Nothing}=nothing)
    stop_at = iterations === nothing ? nothing : iteration(opt) + iterations
    while (stop_at === nothing || iteration(opt) < stop_at) && should_stop(opt) == STOP_NONE
        if asks_left(opt) > 0
            theta, id = ask!(opt)
            tell!(opt, id, f(theta))
        else
            step!(opt)
        end
    end
    mean(opt)
end

# npgpe_optimize's callback: the Julia objective and the exception it threw.
mutable struct Objective
    f::Any
    dim::Int
    sign::Float64
    error::Any
end

function objective_trampoline(theta::Ptr{Cdouble}, user::Ptr{Cvoid})::Cdouble
    o = unsafe_pointer_to_objref(user)::Objective
    try
        Cdouble(o.sign * o.f(copy(unsafe_wrap(Array, theta, o.dim))))
    catch e
        o.error = e
        NaN # ends npgpe_optimize, which keeps the sample pending
    end
end

"""
    run!(f, opt) -> StopReason

The whole loop in libnpgpe (`npgpe_optimize`) until a stop criterion holds.
An exception thrown by `f`, or a NaN it returns, ends it and is rethrown (an
`NPGPEError` ENUMERIC for NaN); nothing is lost: `run!` again evaluates the
failed sample first.
"""
function run!(f, opt::Optimizer)
    o = Objective(f, opt.dim, opt.sign, nothing)
    cb = @cfunction(objective_trampoline, Cdouble, (Ptr{Cdouble}, Ptr{Cvoid}))
    reason = Ref{Cint}(0)
    s = GC.@preserve o ccall((:npgpe_optimize, libnpgpe), Cint,
                             (Ptr{Cvoid}, Ptr{Cvoid}, Ptr{Cvoid}, Ref{Cint}),
                             opt, cb, pointer_from_objref(o), reason)
    o.error === nothing || throw(o.error)
    check(opt, s, :npgpe_optimize)
    StopReason(reason[])
end

# ---- getters ------------------------------------------------------------------

function get_vector(opt::Optimizer, n::Int, f::Symbol)
    v = Vector{Cdouble}(undef, n)
    s = if f === :npgpe_get_mean
        ccall((:npgpe_get_mean, libnpgpe), Cint, (Ptr{Cvoid}, Ptr{Cdouble}), opt, v)
    elseif f === :npgpe_get_average_mean
        ccall((:npgpe_get_average_mean, libnpgpe), Cint, (Ptr{Cvoid}, Ptr{Cdouble}), opt, v)
    elseif f === :npgpe_get_sigma
        ccall((:npgpe_get_sigma, libnpgpe), Cint, (Ptr{Cvoid}, Ptr{Cdouble}), opt, v)
    elseif f === :npgpe_get_gradient
        ccall((:npgpe_get_gradient, libnpgpe), Cint, (Ptr{Cvoid}, Ptr{Cdouble}), opt, v)
    elseif f === :npgpe_get_gradient_stderr
        ccall((:npgpe_get_gradient_stderr, libnpgpe), Cint, (Ptr{Cvoid}, Ptr{Cdouble}), opt, v)
    elseif f === :npgpe_get_hessian_stderr
        ccall((:npgpe_get_hessian_stderr, libnpgpe), Cint, (Ptr{Cvoid}, Ptr{Cdouble}), opt, v)
    else
        ccall((:npgpe_get_hessian, libnpgpe), Cint, (Ptr{Cvoid}, Ptr{Cdouble}), opt, v)
    end
    check(opt, s, f)
    v
end

"""The mean μ of the search distribution (with bounds, its image in the box)."""
mean(opt::Optimizer) = get_vector(opt, opt.dim, :npgpe_get_mean)
"""The average of the means over the last fifth of the budget (`set_max_evaluations!`;
without a budget, over the last 20 to 36 % of the returns told) where it lies within one
σ of the mean; the mean otherwise, or before that. The point to deploy under noise."""
average_mean(opt::Optimizer) = get_vector(opt, opt.dim, :npgpe_get_average_mean)
"""The standard deviations σ."""
sigma(opt::Optimizer) = get_vector(opt, opt.dim, :npgpe_get_sigma)
"""The last step's gradient estimate."""
gradient(opt::Optimizer) = get_vector(opt, opt.dim, :npgpe_get_gradient)
"""The last step's raw Hessian estimate (Newton only), dim × dim."""
function hessian(opt::Optimizer)
    # C fills it row-major; the estimate is symmetric, the transpose is for honesty.
    permutedims(reshape(get_vector(opt, opt.dim^2, :npgpe_get_hessian), opt.dim, opt.dim))
end
"""Standard errors of the last gradient estimate (Inf where unknown)."""
gradient_stderr(opt::Optimizer) = get_vector(opt, opt.dim, :npgpe_get_gradient_stderr)
"""Standard errors of the last Hessian estimate (Newton only), dim × dim."""
hessian_stderr(opt::Optimizer) =
    permutedims(reshape(get_vector(opt, opt.dim^2, :npgpe_get_hessian_stderr), opt.dim, opt.dim))

"""(b_grad, b_hess) used by the last step."""
function baselines(opt::Optimizer)
    g, h = Ref{Cdouble}(0), Ref{Cdouble}(0)
    check(opt, ccall((:npgpe_get_baselines, libnpgpe), Cint,
                     (Ptr{Cvoid}, Ref{Cdouble}, Ref{Cdouble}), opt, g, h), :npgpe_get_baselines)
    (g[], h[])
end

function hessian_modified(opt::Optimizer)
    m = Ref{Cint}(0)
    check(opt, ccall((:npgpe_get_hessian_modified, libnpgpe), Cint, (Ptr{Cvoid}, Ref{Cint}),
                     opt, m), :npgpe_get_hessian_modified)
    m[] != 0
end

"""The NPGPE_FLAG_* bits (FLAG_HESSIAN_MODIFIED, ...) of the last iteration."""
function step_flags(opt::Optimizer)
    f = Ref{Cuint}(0)
    check(opt, ccall((:npgpe_get_step_flags, libnpgpe), Cint, (Ptr{Cvoid}, Ref{Cuint}), opt, f),
          :npgpe_get_step_flags)
    f[]
end

function step_length(opt::Optimizer)
    t = Ref{Cdouble}(0)
    check(opt, ccall((:npgpe_get_step_length, libnpgpe), Cint, (Ptr{Cvoid}, Ref{Cdouble}),
                     opt, t), :npgpe_get_step_length)
    t[]
end

iteration(opt::Optimizer) = Int(ccall((:npgpe_iteration, libnpgpe), Csize_t, (Ptr{Cvoid},), opt))
dim(opt::Optimizer) = Int(ccall((:npgpe_dim, libnpgpe), Csize_t, (Ptr{Cvoid},), opt))
batch_size(opt::Optimizer) =
    Int(ccall((:npgpe_batch_size, libnpgpe), Csize_t, (Ptr{Cvoid},), opt))
pending(opt::Optimizer) = Int(ccall((:npgpe_pending, libnpgpe), Csize_t, (Ptr{Cvoid},), opt))

function Base.show(io::IO, opt::Optimizer)
    if isopen(opt)
        print(io, "NPGPE.Optimizer(dim=", opt.dim, ", batch_size=", batch_size(opt),
              ", iteration=", iteration(opt), ")")
    else
        print(io, "NPGPE.Optimizer(closed)")
    end
end

# ---- checkpoint ---------------------------------------------------------------

"""
    checkpoint(opt) -> Vector{UInt8}

The whole state (`npgpe_save`); `Optimizer(blob)` continues bit-identically.
"""
function checkpoint(opt::Optimizer)
    needed = Ref{Csize_t}(0)
    check(opt, ccall((:npgpe_save, libnpgpe), Cint, (Ptr{Cvoid}, Ptr{Cvoid}, Csize_t, Ref{Csize_t}),
                     opt, C_NULL, 0, needed), :npgpe_save)
    blob = Vector{UInt8}(undef, needed[])
    check(opt, ccall((:npgpe_save, libnpgpe), Cint, (Ptr{Cvoid}, Ptr{Cvoid}, Csize_t, Ref{Csize_t}),
                     opt, blob, length(blob), needed), :npgpe_save)
    resize!(blob, needed[])
end

function checkpoint_problem(data::Vector{UInt8})
    msg = zeros(UInt8, 512)
    s = ccall((:npgpe_validate_checkpoint, libnpgpe), Cint,
              (Ptr{Cvoid}, Csize_t, Ptr{UInt8}, Csize_t), data, length(data), msg, length(msg))
    text = GC.@preserve msg unsafe_string(pointer(msg))
    s == 0 ? "" : (isempty(text) ? status_string(s) : text)
end

"""
    validate_checkpoint(blob)

Throws an `NPGPEError` (ECORRUPT, with the reason) unless `blob` would load.
"""
function validate_checkpoint(blob::AbstractVector{UInt8})
    data = Vector{UInt8}(blob)
    problem = checkpoint_problem(data)
    isempty(problem) || throw(NPGPEError(Cint(ECORRUPT), problem, :npgpe_validate_checkpoint))
    nothing
end

# ---- theory -------------------------------------------------------------------

"""
    hessian_sample_bound(sigma, gamma, horizon, r_min, r_max, eps, delta)

Theorem IV.4: samples for an eps-accurate Hessian with probability 1 - delta.
Throws `ArgumentError` where the C function returns NaN.
"""
function hessian_sample_bound(sigma::AbstractVector{<:Real}, gamma::Real, horizon::Integer,
                              r_min::Real, r_max::Real, eps::Real, delta::Real)
    s = Vector{Cdouble}(sigma)
    n = ccall((:npgpe_hessian_sample_bound, libnpgpe), Cdouble,
              (Csize_t, Ptr{Cdouble}, Cdouble, Csize_t, Cdouble, Cdouble, Cdouble, Cdouble),
              length(s), s, gamma, horizon, r_min, r_max, eps, delta)
    isnan(n) && throw(ArgumentError("an argument is outside its domain (see npgpe.h)"))
    n
end

end # module
