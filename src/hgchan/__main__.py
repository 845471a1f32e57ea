from hgchan._start import main

main()
