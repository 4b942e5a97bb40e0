! Fortran binding of libnpgpe (include/npgpe.h) through iso_c_binding.
!
! Two layers, both public:
!  - c_npgpe_<name>: bind(c) interfaces of every function of npgpe.h, with the
!    C types (type(c_ptr) handles, integer(c_size_t) sizes, ...), and the
!    header's constants: written from the header at build time by
!    gen_interfaces.py in place of the include line of npgpe_c.inc below (the
!    build compiles the result, npgpe_module.f90); check_interfaces.py checks
!    them (meson test).
!  - npgpe_<name>: the same calls in Fortran terms: assumed-shape arrays whose
!    size gives the dimension, default integers, logicals for on/off, and
!    deferred-length character results for the C strings. Functions return
!    the npgpe_status code (NPGPE_OK = 0); npgpe_last_error(h) has the message.
!    Those that only translate types are generated too (npgpe_f.inc); this
!    file holds the ones with other arrays, buffers and messages.
!
! The handle is a type(c_ptr), c_null_ptr when there is none:
!     type(c_ptr) :: h
!     status = npgpe_create(h, NPGPE_NEWTON, mean0, sigma, 200)
!     ... npgpe_sample(h, theta, id) / npgpe_report_return(h, id, ret) / npgpe_step(h)
!     call npgpe_destroy(h)
module npgpe
    use, intrinsic :: iso_c_binding
    implicit none
    private

    ! The constants and the bind(c) interfaces of npgpe.h, c_npgpe_<name> for
    ! every function, and the public statement (gen_interfaces.py, at build time).
    include 'npgpe_c.inc'

    interface
        ! from the C library, to measure the strings above
        function c_strlen(s) bind(c, name='strlen')
            import
            type(c_ptr), value :: s
            integer(c_size_t) :: c_strlen
        end function
    end interface

contains

    ! The npgpe_<name> functions that only translate types (gen_interfaces.py).
    include 'npgpe_f.inc'

    ! A NUL-terminated C string as a Fortran character (deferred length).
    function c_to_f_string(p) result(s)
        type(c_ptr), intent(in) :: p
        character(len=:), allocatable :: s
        character(kind=c_char), pointer :: chars(:)
        integer :: i, n
        if (.not. c_associated(p)) then
            s = ''
            return
        end if
        n = int(c_strlen(p))
        call c_f_pointer(p, chars, [n])
        allocate (character(len=n) :: s)
        do i = 1, n
            s(i:i) = chars(i)
        end do
    end function

    pure function c_bool_int(on) result(i)
        logical, intent(in) :: on
        integer(c_int) :: i
        i = merge(1_c_int, 0_c_int, on)
    end function

    ! ---- lifetime -------------------------------------------------------------

    ! The text of a NUL-terminated character buffer.
    function buffer_to_f_string(buf) result(s)
        character(kind=c_char), intent(in) :: buf(:)
        character(len=:), allocatable :: s
        integer :: i, n
        n = 0
        do while (n < size(buf))
            if (buf(n + 1) == c_null_char) exit
            n = n + 1
        end do
        allocate (character(len=n) :: s)
        do i = 1, n
            s(i:i) = buf(i)
        end do
    end function

    !> Creates an optimizer over size(mean0) parameters; h is c_null_ptr on
    !> failure, and then msg (if present) says why, naming the argument
    !> (npgpe_validate_create); "" on success.
    integer function npgpe_create(h, method, mean0, sigma, batch_size, seed, msg) result(status)
        type(c_ptr), intent(out) :: h
        integer, intent(in) :: method, batch_size
        real(c_double), intent(in) :: mean0(:), sigma(:)
        integer(c_int64_t), intent(in), optional :: seed
        character(len=:), allocatable, intent(out), optional :: msg
        integer(c_int64_t) :: s
        character(kind=c_char) :: buf(512)
        character(len=64) :: sizes
        h = c_null_ptr
        if (present(msg)) msg = ''
        if (size(sigma) /= size(mean0) .or. batch_size < 0) then
            status = NPGPE_EINVAL
            if (size(sigma) /= size(mean0)) then
                write (sizes, '(a, i0, a, i0)') 'sigma has ', size(sigma), ' values, mean0 ', &
                    size(mean0)
            else
                write (sizes, '(a, i0)') 'batch_size must not be negative, got ', batch_size
            end if
            if (present(msg)) msg = trim(sizes)
            return
        end if
        s = 0
        if (present(seed)) s = seed
        status = c_npgpe_create(h, int(method, c_int), int(size(mean0), c_size_t), mean0, &
                                sigma, int(batch_size, c_size_t), s)
        if (status /= NPGPE_OK .and. present(msg)) then
            buf = c_null_char
            status = c_npgpe_validate_create(int(method, c_int), int(size(mean0), c_size_t), &
                                             mean0, sigma, int(batch_size, c_size_t), s, buf, &
                                             int(size(buf), c_size_t))
            msg = buffer_to_f_string(buf)
        end if
    end function

    !> Newton PGPE with the recommended options and a batch size of its own
    !> (npgpe_create_recommended); msg, if present, receives the reason of a refusal.
    integer function npgpe_create_recommended(h, mean0, sigma, seed, msg) result(status)
        type(c_ptr), intent(out) :: h
        real(c_double), intent(in) :: mean0(:), sigma(:)
        integer(c_int64_t), intent(in), optional :: seed
        character(len=:), allocatable, intent(out), optional :: msg
        integer(c_int64_t) :: s
        character(kind=c_char) :: buf(512)
        h = c_null_ptr
        if (present(msg)) msg = ''
        if (size(sigma) /= size(mean0)) then
            status = NPGPE_EINVAL
            if (present(msg)) msg = 'sigma and mean0 differ in size'
            return
        end if
        s = 0
        if (present(seed)) s = seed
        status = c_npgpe_create_recommended(h, int(size(mean0), c_size_t), mean0, sigma, s)
        if (status /= NPGPE_OK .and. present(msg)) then
            buf = c_null_char
            status = c_npgpe_validate_create_recommended(int(size(mean0), c_size_t), mean0, sigma, &
                                                         s, buf, int(size(buf), c_size_t))
            msg = buffer_to_f_string(buf)
        end if
    end function

    !> Releases the handle and sets it to c_null_ptr (a null handle is a no-op).
    subroutine npgpe_destroy(h)
        type(c_ptr), intent(inout) :: h
        call c_npgpe_destroy(h)
        h = c_null_ptr
    end subroutine

    ! ---- ask / tell -----------------------------------------------------------

    !> Ask: theta (at least npgpe_dim(h) values) receives a sample, id its id.
    integer function npgpe_sample(h, theta, id) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(inout) :: theta(:)
        integer(c_int64_t), intent(out) :: id
        id = 0
        if (size(theta) < npgpe_dim(h)) then
            status = NPGPE_EINVAL
            return
        end if
        status = c_npgpe_sample(h, theta, id)
    end function

    !> size(ids) samples at once: sample j in thetas(:, j) (dim rows).
    integer function npgpe_sample_batch(h, thetas, ids) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(inout) :: thetas(:, :)
        integer(c_int64_t), intent(inout) :: ids(:)
        if (size(thetas, 1) /= npgpe_dim(h) .or. size(thetas, 2) < size(ids)) then
            status = NPGPE_EINVAL
            return
        end if
        status = c_npgpe_sample_batch(h, int(size(ids), c_size_t), thetas, ids)
    end function

    integer function npgpe_report_batch(h, ids, returns) result(status)
        type(c_ptr), intent(in) :: h
        integer(c_int64_t), intent(in) :: ids(:)
        real(c_double), intent(in) :: returns(:)
        if (size(returns) /= size(ids)) then
            status = NPGPE_EINVAL
            return
        end if
        status = c_npgpe_report_batch(h, int(size(ids), c_size_t), ids, returns)
    end function

    ! ---- getters --------------------------------------------------------------

    !> Whether an array of shape s is dim x dim for the handle h.
    logical function dim_square(h, s)
        type(c_ptr), intent(in) :: h
        integer, intent(in) :: s(2)
        integer :: d
        d = npgpe_dim(h)
        dim_square = s(1) == d .and. s(2) == d
    end function

    !> The last raw Hessian estimate as a dim x dim matrix (C stores it row-major).
    integer function npgpe_get_hessian(h, hess) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(out) :: hess(:, :)
        real(c_double), allocatable :: rows(:)
        if (.not. dim_square(h, shape(hess))) then
            status = NPGPE_EINVAL
            return
        end if
        allocate (rows(size(hess)))
        status = c_npgpe_get_hessian(h, rows)
        if (status == NPGPE_OK) hess = transpose(reshape(rows, shape(hess)))
    end function

    !> Standard errors of the last Hessian estimate, dim x dim (symmetric, as the estimate).
    integer function npgpe_get_hessian_stderr(h, se) result(status)
        type(c_ptr), intent(in) :: h
        real(c_double), intent(out) :: se(:, :)
        if (.not. dim_square(h, shape(se))) then
            status = NPGPE_EINVAL
            return
        end if
        status = c_npgpe_get_hessian_stderr(h, se)
    end function

    integer function npgpe_get_hessian_modified(h, modified) result(status)
        type(c_ptr), intent(in) :: h
        logical, intent(out) :: modified
        integer(c_int) :: m
        status = c_npgpe_get_hessian_modified(h, m)
        modified = m /= 0
    end function

    ! ---- checkpoint -----------------------------------------------------------

    !> The whole state as bytes; npgpe_load(h2, blob) continues bit-identically.
    integer function npgpe_save(h, blob) result(status)
        type(c_ptr), intent(in) :: h
        integer(c_int8_t), allocatable, target, intent(out) :: blob(:)
        integer(c_size_t) :: needed, cap
        needed = 0
        status = c_npgpe_save(h, c_null_ptr, 0_c_size_t, needed)
        if (status /= NPGPE_OK) return
        cap = needed
        allocate (blob(cap))
        status = c_npgpe_save(h, c_loc(blob), cap, needed)
    end function

    integer function npgpe_load(h, blob) result(status)
        type(c_ptr), intent(out) :: h
        integer(c_int8_t), intent(in) :: blob(:)
        status = c_npgpe_load(h, blob, int(size(blob), c_size_t))
    end function

    !> What npgpe_load would return for blob; msg receives the reason ("" if valid).
    integer function npgpe_validate_checkpoint(blob, msg) result(status)
        integer(c_int8_t), intent(in) :: blob(:)
        character(len=:), allocatable, intent(out) :: msg
        character(kind=c_char) :: buf(512)
        buf = c_null_char
        status = c_npgpe_validate_checkpoint(blob, int(size(blob), c_size_t), buf, &
                                             int(size(buf), c_size_t))
        msg = buffer_to_f_string(buf)
    end function

    ! ---- stop criteria, best so far, bounds, whole loop --------------------------

    !> The whole loop: objective is a bind(c) function
    !>     real(c_double) function f(theta, user) bind(c)
    !>         real(c_double), intent(in) :: theta(*)   (dim values)
    !>         type(c_ptr), value :: user
    !> passed as c_funloc(f); reason receives the NPGPE_STOP_* that ended it.
    integer function npgpe_optimize(h, objective, user, reason) result(status)
        type(c_ptr), intent(in) :: h
        type(c_funptr), intent(in) :: objective
        type(c_ptr), intent(in) :: user
        integer, intent(out) :: reason
        integer(c_int) :: r
        status = c_npgpe_optimize(h, objective, user, r)
        reason = int(r)
    end function

    ! ---- theory ----------------------------------------------------------------

    !> Theorem IV.4's number of samples; NaN outside the domain.
    real(c_double) function npgpe_hessian_sample_bound(sigma, gamma, horizon, r_min, r_max, &
                                                       eps, delta) result(n)
        real(c_double), intent(in) :: sigma(:), gamma, r_min, r_max, eps, delta
        integer, intent(in) :: horizon
        n = c_npgpe_hessian_sample_bound(int(size(sigma), c_size_t), sigma, gamma, &
                                         int(max(horizon, 0), c_size_t), r_min, r_max, eps, delta)
    end function

end module npgpe
