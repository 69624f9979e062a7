# can_drive
