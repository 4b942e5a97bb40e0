! Newton PGPE from Fortran through the ask/tell loop, on an objective written
! here: J(theta) = 5 - 1/2 (theta - t)^T M (theta - t), whose maximizer is t.
! Also: the version agrees with the module's constants, errors come back as
! status codes with the library's message, and a checkpoint continues exactly.
program test_quadratic
    use, intrinsic :: iso_c_binding
    use, intrinsic :: ieee_arithmetic, only: ieee_value, ieee_quiet_nan
    use npgpe
    implicit none

    integer, parameter :: d = 3, batch = 2000, iterations = 6
    real(c_double), parameter :: t(d) = [1.0d0, -2.0d0, 0.5d0]
    real(c_double), parameter :: M(d, d) = reshape([3.0d0, 0.5d0, 0.0d0, &
                                                    0.5d0, 2.0d0, 0.3d0, &
                                                    0.0d0, 0.3d0, 1.0d0], [d, d])
    type(c_ptr) :: h, h2
    real(c_double) :: theta(d), theta2(d), mu(d), thetas(d, batch), returns(batch)
    integer(c_int64_t) :: id, id2, ids(batch)
    integer(c_int8_t), allocatable :: blob(:)
    character(len=:), allocatable :: msg
    integer :: it, j, major, minor, patch
    logical :: modified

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
    print '(a)', 'ok'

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
