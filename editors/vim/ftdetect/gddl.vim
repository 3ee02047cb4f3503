" GDDL (Grasp Domain Definition Language) files.
autocmd BufRead,BufNewFile *.gddl setfiletype gddl
