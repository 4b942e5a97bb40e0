# Run with `julia --project=. -e 'using Pkg; Pkg.test()'` and libnpgpe.so.1
# on the loader path (or NPGPE_LIBRARY=/path/to/libnpgpe.so.1).
# Not run by meson test: no Julia runtime on the build machines. meson runs
# bindings/julia/check_ccalls.py, which checks every ccall against npgpe.h.
using NPGPE
using Test

const M = [3.0 0.5 0.0; 0.5 2.0 0.3; 0.0 0.3 1.0]
const T = [1.0, -2.0, 0.5]
quadratic(theta) = 5.0 - 0.5 * (theta - T)' * M * (theta - T)

@testset "NPGPE.jl" begin
    @test NPGPE.library_version().major == 1

    @testset "Newton PGPE converges on a quadratic" begin
        Optimizer(zeros(3), fill(0.5, 3), 2000; seed=11, antithetic=true) do opt
            for _ in 1:6
                thetas, ids = ask_batch!(opt, batch_size(opt))
                tell_batch!(opt, ids, [quadratic(thetas[:, j]) for j in 1:length(ids)])
                step!(opt)
            end
            @test iteration(opt) == 6
            @test maximum(abs.(mean(opt) .- T)) < 0.05
        end
    end

    @testset "errors carry npgpe_last_error" begin
        opt = Optimizer([0.0, 0.0], [1.0, 1.0], 4; seed=1)
        err = try
            tell!(opt, 987654321, 1.0)
            nothing
        catch e
            e
        end
        @test err isa NPGPEError
        @test err.code == Cint(NPGPE.EUNKNOWN_ID)
        @test !isempty(err.message) && err.message == last_error(opt)
        @test_throws NPGPEError step!(opt)
        theta, id = ask!(opt)
        @test_throws NPGPEError tell!(opt, id, NaN)
        @test pending(opt) == 1
        tell!(opt, id, 1.0)
        @test last_error(opt) == ""
        @test_throws NPGPEError Optimizer([0.0], [-1.0], 4)
        close(opt)
        @test !isopen(opt)
        @test_throws NPGPEError ask!(opt)
        close(opt)  # twice is harmless
    end

    @testset "checkpoint continues identically" begin
        a = Optimizer(zeros(3), fill(0.5, 3), 8; seed=9)
        theta, id = ask!(a)
        tell!(a, id, quadratic(theta))
        b = Optimizer(checkpoint(a))
        @test ask!(a) == ask!(b)
        blob = checkpoint(a)
        blob[div(length(blob), 2)] ⊻= 0xff
        @test_throws NPGPEError validate_checkpoint(blob)
        @test_throws NPGPEError Optimizer(blob)
    end

    @testset "optimize! counts iterations under every step control" begin
        for control in instances(StepControl)
            Optimizer(zeros(3), fill(0.5, 3), 60; seed=3, step_control=control,
                      no_progress_iterations=0) do opt
                optimize!(quadratic, opt, 10)
                @test iteration(opt) == 10
                optimize!(quadratic, opt, 2)
                @test iteration(opt) == 12
            end
        end
    end

    @testset "stop criteria, best, minimize" begin
        Optimizer(zeros(3), fill(0.5, 3), 10; max_evaluations=25) do opt
            optimize!(quadratic, opt)
            @test should_stop(opt) == STOP_MAX_EVALUATIONS
            @test evaluations(opt) == 25 && iteration(opt) == 2 && asks_left(opt) == 0
        end
        Optimizer(zeros(3), fill(0.5, 3), 10; seed=2, max_evaluations=100) do opt
            means = Vector{Float64}[]
            while evaluations(opt) < 100
                optimize!(quadratic, opt, 1)
                evaluations(opt) >= 80 && push!(means, mean(opt))
            end
            @test length(means) == 3
            avg, m, s = sum(means) ./ 3, mean(opt), sigma(opt)
            want = sqrt(sum(((avg .- m) ./ s) .^ 2) / 3) <= 1 ? avg : m  # within one σ
            @test maximum(abs.(average_mean(opt) .- want)) < 1e-13
        end
        cost(theta) = -quadratic(theta)
        Optimizer(zeros(3), fill(0.5, 3), 60; seed=4, minimize=true) do opt
            set_target_return!(opt, -4.9)
            @test target_return(opt) == -4.9
            @test run!(cost, opt) == STOP_TARGET
            theta, value = best(opt)
            @test value <= -4.9 && value ≈ cost(theta)
        end
    end

    @testset "run! with a failing objective loses nothing" begin
        Optimizer(zeros(3), fill(0.5, 3), 20; seed=5, max_evaluations=100) do opt
            calls = Ref(0)
            f(theta) = (calls[] += 1) == 7 ? error("flaky") : quadratic(theta)
            @test_throws ErrorException run!(f, opt)
            @test evaluations(opt) == 6 && pending(opt) == 1
            @test run!(f, opt) == STOP_MAX_EVALUATIONS
            @test evaluations(opt) == 100 && calls[] == 101
        end
    end

    @testset "bounds: no sample outside, the face optimum reached" begin
        Optimizer([0.0, 0.0], [0.3, 0.3], 100; seed=6, bounds=([-1.0, -1.0], [0.5, 1.0]),
                  step_control=STEP_LINE_SEARCH, sigma_adaptation=true, max_evaluations=15000,
                  no_progress_iterations=0) do opt
            f(theta) = -sum((theta .- [1.0, -2.0]) .^ 2)
            while should_stop(opt) == STOP_NONE
                if asks_left(opt) > 0
                    theta, id = ask!(opt)
                    @test all(theta .>= [-1.0, -1.0]) && all(theta .<= [0.5, 1.0])
                    tell!(opt, id, f(theta))
                else
                    step!(opt)
                end
            end
            @test maximum(abs.(mean(opt) .- [0.5, -1.0])) < 1e-3
        end
    end

    @testset "create refusals name the argument" begin
        err = try
            Optimizer([0.0, NaN], [1.0, 1.0], 10)
        catch e
            e
        end
        @test err isa NPGPEError && occursin("mean0[1]", err.message)
        err = try
            Optimizer([0.0], [1.0], 1)
        catch e
            e
        end
        @test occursin("batch_size", err.message)
    end

    @testset "Theorem IV.4" begin
        sigma = [0.5, 2.0]
        s = sum(1 / (sigma[i]^2 * sigma[j]^2) for i in 1:2 for j in i:2)
        expected = (1 - 0.9^10)^2 / (0.1^2 * 0.05 * (1 - 0.9)^2) * (1.0^2 - 0.1^2) * s
        @test hessian_sample_bound(sigma, 0.9, 10, 0.1, 1.0, 0.1, 0.05) ≈ expected rtol = 1e-12
    end
end
