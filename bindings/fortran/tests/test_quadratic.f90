! Newton PGPE from Fortran through the ask/tell loop, on an objective written
! here: J(theta) = 5 - 1/2 (theta - t)^T M (theta - t), whose maximizer is t.
! Also: the version agrees with the module's constants, errors come back as
! status codes with the library's message, a refused create says why, a
! checkpoint continues exactly, the ask/tell loop counts iterations (not
! phases) under every step control, and npgpe_optimize spends its budget.
module quadratic_objective
    use, intrinsic :: iso_c_binding
    implicit none
    integer, parameter :: d = 3
    real(c_double), parameter :: t(d) = [1.0d0, -2.0d0, 0.5d0]
    real(c_double), parameter :: M(d, d) = reshape([3.0d0, 0.5d0, 0.0d0, &
                                                    0.5d0, 2.0d0, 0.3d0, &
                                                    0.0d0, 0.3d0, 1.0d0], [d, d])
    integer :: calls = 0

contains

    function objective(x) result(J)
        real(c_double), intent(in) :: x(:)
        real(c_double) :: J, e(d)
        integer :: i, k
        e = x(1:d) - t
        J = 5.0d0
        do k = 1, d
            do i = 1, d
                J = J - 0.5d0 * e(i) * M(i, k) * e(k)
            end do
        end do
    end function

    ! The objective as npgpe_optimize calls it.
    function c_objective(theta, user) result(J) bind(c)
        real(c_double), intent(in) :: theta(d)
        type(c_ptr), value :: user
        real(c_double) :: J
        if (c_associated(user)) error stop 'no user data was passed'
        calls = calls + 1
        J = objective(theta)
    end function
end module

program test_quadratic
    use, intrinsic :: iso_c_binding
    use, intrinsic :: ieee_arithmetic, only: ieee_value, ieee_quiet_nan
    use npgpe
    use quadratic_objective
    implicit none

    integer, parameter :: batch = 2000, iterations = 6
    type(c_ptr) :: h, h2
    real(c_double) :: theta(d), theta2(d), mu(d), thetas(d, batch), returns(batch)
    integer(c_int64_t) :: id, id2, ids(batch)
    integer(c_int8_t), allocatable :: blob(:)
    character(len=:), allocatable :: msg
    integer :: it, j, major, minor, patch, control, reason
    logical :: modified
    real(c_double) :: best_theta(d), best_ret
    type(c_funptr) :: f

    call npgpe_version(major, minor, patch)
    print '(a, i0, ".", i0, ".", i0, a, a)', 'libnpgpe ', major, minor, patch, ', ', &
        npgpe_version_string()
    if (major /= NPGPE_VERSION_MAJOR .or. minor /= NPGPE_VERSION_MINOR .or. &
        patch /= NPGPE_VERSION_PATCH) error stop 'library and module versions differ'

    ! ---- convergence: mirrored pairs, 500 pairs per estimate -------------------
    call expect(npgpe_create(h, NPGPE_NEWTON, [0.0d0, 0.0d0, 0.0d0], [0.5d0, 0.5d0, 0.5d0], &
                             batch, 11_c_int64_t), NPGPE_OK, 'create')
    call expect(npgpe_set_antithetic(h, .true.), NPGPE_OK, 'set_antithetic')
    do it = 1, iterations
        if (mod(it, 2) == 1) then
            ! one at a time ...
            do j = 1, batch
                call expect(npgpe_sample(h, theta, id), NPGPE_OK, 'sample')
                call expect(npgpe_report_return(h, id, objective(theta)), NPGPE_OK, 'report')
            end do
        else
            ! ... or the whole batch at once
            call expect(npgpe_sample_batch(h, thetas, ids), NPGPE_OK, 'sample_batch')
            do j = 1, batch
                returns(j) = objective(thetas(:, j))
            end do
            call expect(npgpe_report_batch(h, ids, returns), NPGPE_OK, 'report_batch')
        end if
        call expect(npgpe_step(h), NPGPE_OK, 'step')
        call expect(npgpe_get_mean(h, mu), NPGPE_OK, 'get_mean')
        call expect(npgpe_get_hessian_modified(h, modified), NPGPE_OK, 'get_hessian_modified')
        print '(i3, 3f12.6, a, l1)', npgpe_iteration(h), mu, '  modified ', modified
    end do
    if (npgpe_iteration(h) /= iterations) error stop 'iteration count'
    ! 0.05: the error after 6 steps stayed below 0.013 over 30 seeds.
    if (maxval(abs(mu - t)) > 0.05d0) error stop 'Newton PGPE did not converge'
    call npgpe_destroy(h)
    if (c_associated(h)) error stop 'destroy leaves a null handle'

    ! ---- errors: codes and the handle's message --------------------------------
    if (npgpe_create(h, NPGPE_NEWTON, [0.0d0], [-1.0d0], 4) /= NPGPE_EINVAL) &
        error stop 'negative sigma accepted'
    if (c_associated(h)) error stop 'failed create leaves a handle'
    call expect(npgpe_create(h, NPGPE_NEWTON, [0.0d0, 0.0d0], [1.0d0, 1.0d0], 4), NPGPE_OK, 'create')
    call expect(npgpe_report_return(h, 987654321_c_int64_t, 1.0d0), NPGPE_EUNKNOWN_ID, 'unknown id')
    if (len(npgpe_last_error(h)) == 0) error stop 'no message for an unknown id'
    print '(a, a)', 'unknown id: ', npgpe_last_error(h)
    call expect(npgpe_step(h), NPGPE_ESTATE, 'early step')
    call expect(npgpe_sample(h, theta(1:2), id), NPGPE_OK, 'sample')
    call expect(npgpe_report_return(h, id, ieee_value(1.0d0, ieee_quiet_nan)), NPGPE_ENUMERIC, 'NaN')
    if (npgpe_pending(h) /= 1) error stop 'a NaN return must leave the sample pending'
    call expect(npgpe_report_return(h, id, 1.0d0), NPGPE_OK, 'finite after NaN')
    if (len(npgpe_last_error(h)) /= 0) error stop 'a success clears the message'
    if (len(npgpe_status_string(NPGPE_EINVAL)) == 0) error stop 'status string'

    ! ---- checkpoint ------------------------------------------------------------
    call expect(npgpe_save(h, blob), NPGPE_OK, 'save')
    call expect(npgpe_validate_checkpoint(blob, msg), NPGPE_OK, 'validate')
    call expect(npgpe_load(h2, blob), NPGPE_OK, 'load')
    call expect(npgpe_sample(h, theta(1:2), id), NPGPE_OK, 'sample')
    call expect(npgpe_sample(h2, theta2(1:2), id2), NPGPE_OK, 'sample loaded')
    if (id /= id2 .or. maxval(abs(theta(1:2) - theta2(1:2))) > 0.0d0) error stop 'checkpoint does not continue'
    blob(size(blob) / 2) = not(blob(size(blob) / 2))
    call expect(npgpe_validate_checkpoint(blob, msg), NPGPE_ECORRUPT, 'damaged checkpoint')
    print '(a, a)', 'damaged checkpoint: ', msg
    if (len(msg) == 0) error stop 'no reason for a damaged checkpoint'
    call npgpe_destroy(h)
    call npgpe_destroy(h2)

    ! ---- a refused create says why, naming the argument --------------------------
    if (npgpe_create(h, NPGPE_NEWTON, [0.0d0, 0.0d0], [1.0d0, -1.0d0], 4, msg=msg) /= &
        NPGPE_EINVAL) error stop 'negative sigma accepted'
    print '(a, a)', 'refused: ', msg
    if (index(msg, 'sigma[1]') == 0) error stop 'the reason does not name sigma[1]'
    if (npgpe_create(h, NPGPE_NEWTON, [0.0d0], [1.0d0, 1.0d0], 4, msg=msg) /= NPGPE_EINVAL) &
        error stop 'sizes that differ accepted'
    if (index(msg, 'sigma has 2 values') == 0) error stop 'the wrapper''s refusal has no reason'

    ! ---- the loop counts iterations, not phases, under every step control --------
    do control = NPGPE_STEP_UNIT, NPGPE_STEP_TRUST_REGION
        call expect(npgpe_create(h, NPGPE_NEWTON, [0.0d0, 0.0d0, 0.0d0], [0.5d0, 0.5d0, 0.5d0], &
                                 60, 3_c_int64_t), NPGPE_OK, 'create')
        call expect(npgpe_set_step_control(h, control), NPGPE_OK, 'set_step_control')
        do while (npgpe_iteration(h) < 5)
            if (npgpe_asks_left(h) > 0) then
                call expect(npgpe_sample(h, theta, id), NPGPE_OK, 'sample')
                call expect(npgpe_report_return(h, id, objective(theta)), NPGPE_OK, 'report')
            else
                call expect(npgpe_step(h), NPGPE_OK, 'step')
            end if
        end do
        if (npgpe_iteration(h) /= 5) error stop 'iteration count under step control'
        call npgpe_destroy(h)
    end do

    ! ---- the whole loop with a budget --------------------------------------------
    call expect(npgpe_create(h, NPGPE_NEWTON, [0.0d0, 0.0d0, 0.0d0], [0.5d0, 0.5d0, 0.5d0], &
                             40, 5_c_int64_t), NPGPE_OK, 'create')
    call expect(npgpe_set_step_control(h, NPGPE_STEP_LINE_SEARCH), NPGPE_OK, 'set_step_control')
    call expect(npgpe_set_max_evaluations(h, 300_c_int64_t), NPGPE_OK, 'set_max_evaluations')
    calls = 0
    f = c_funloc(c_objective)
    call expect(npgpe_optimize(h, f, c_null_ptr, reason), NPGPE_OK, 'optimize')
    if (reason /= NPGPE_STOP_MAX_EVALUATIONS) error stop 'optimize: wrong stop reason'
    if (calls /= 300) error stop 'optimize: objective calls'
    if (npgpe_evaluations(h) /= 300_c_int64_t) error stop 'optimize: evaluations'
    if (npgpe_should_stop(h) /= NPGPE_STOP_MAX_EVALUATIONS) error stop 'should_stop'
    call expect(npgpe_get_best(h, best_theta, best_ret), NPGPE_OK, 'get_best')
    if (abs(best_ret - objective(best_theta)) > 0.0d0) error stop 'best return is not its theta''s'
    print '(a, a, a, f10.6)', 'optimize: ', npgpe_stop_reason_string(reason), ', best ', best_ret
    call npgpe_destroy(h)
    print '(a)', 'ok'

contains

    subroutine expect(status, expected, what)
        integer, intent(in) :: status, expected
        character(len=*), intent(in) :: what
        if (status /= expected) then
            print '(a, a, i0, a, i0, a, a)', what, ': status ', status, ' (expected ', expected, &
                ') ', npgpe_status_string(status)
            if (c_associated(h)) print '(a, a)', 'last error: ', npgpe_last_error(h)
            error stop 1
        end if
    end subroutine

end program test_quadratic
