objmem_test(tracker_test tracker_test.cc objmem_tracking)
