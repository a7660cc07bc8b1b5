<?xml version="1.0" encoding="UTF-8"?>
<add>
    <tlLogic id="209" type="static" programID="utopia" offset="0">
        <phase duration="69" state="GrGGGGg" minDur="45" maxDur="117"/>
        <phase duration="3" state="yrGGGyy" minDur="3" maxDur="3"/>
        <phase duration="7" state="rrGGGrr" minDur="7" maxDur="7"/>
        <phase duration="3" state="rryyyrr" minDur="3" maxDur="3"/>
        <phase duration="3" state="rrrrrrr" minDur="3" maxDur="3"/>
        <phase duration="26" state="rGrrrrr" minDur="26" maxDur="26"/>
        <phase duration="3" state="ryrrrrr" minDur="3" maxDur="3"/>
        <phase duration="3" state="rrrrrrr" minDur="3" maxDur="3"/>
    </tlLogic>
    <tlLogic id="210" type="static" programID="utopia" offset="0">
        <phase duration="34" state="GGgrrrrrGGgrrrGGrrrr" minDur="6" maxDur="84"/>
        <phase duration="5" state="yyyrrrrrGGgrrrGGrrrr" minDur="5" maxDur="5"/>
        <phase duration="3" state="rrrrrrrryyyrrryyrrrr" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrrrrrrrrrrrrrrrrr" minDur="2" maxDur="2"/>
        <phase duration="1" state="rrrGGGGgrrrGGgrrGGGG" minDur="1" maxDur="1"/>
        <phase duration="1" state="rrrGGGGgrrrGGgrrGGGG" minDur="1" maxDur="1"/>
        <phase duration="5" state="rrrGGGGgrrrGGgrrGGGG" minDur="5" maxDur="5"/>
        <phase duration="3" state="rrrGGGGgrrrGGgrrGGGG" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrGGGGgrrrGGgrrGGGG" minDur="2" maxDur="2"/>
        <phase duration="10" state="rrrGGGGgrrrGGgrrGGGG" minDur="10" maxDur="10"/>
        <phase duration="5" state="rrrGGGGgrrrGGgrrGGGG" minDur="5" maxDur="5"/>
        <phase duration="3" state="rrrGGGGgrrryyyrryyyy" minDur="3" maxDur="3"/>
        <phase duration="4" state="rrrGGGGGrrrrrrrrrrrr" minDur="4" maxDur="4"/>
        <phase duration="1" state="rrrGGGGGrrrrrrrrrrrr" minDur="1" maxDur="1"/>
        <phase duration="5" state="rrrGGGGGrrrrrrrrrrrr" minDur="5" maxDur="5"/>
        <phase duration="3" state="rrryyyyyrrrrrrrrrrrr" minDur="3" maxDur="3"/>
        <phase duration="3" state="rrrrrrrrrrrrrrrrrrrr" minDur="3" maxDur="3"/>
    </tlLogic>
    <tlLogic id="219" type="static" programID="utopia" offset="0">
        <phase duration="24" state="GrrrrrrrrrrGGGGG"/>
        <phase duration="6" state="GrrrrrrrrrrGGGGG"/>
        <phase duration="3" state="yrrrrrrrrrrGGGGy"/>
        <phase duration="3" state="rrrrrrrrrrrGGGGr"/>
        <phase duration="9" state="rrrGGGrrrrrGGGGr"/>
        <phase duration="3" state="rrrGGGgrrrryyyyr"/>
        <phase duration="3" state="rrrGGGGrrrrrrrrr"/>
        <phase duration="3" state="rrrGGGGrrrrrrrrr"/>
        <phase duration="3" state="rrrGGGGrrrrrrrrr"/>
        <phase duration="3" state="rrrGGGGrrrrrrrrr"/>
        <phase duration="3" state="rrryyyyrrrrrrrrr"/>
        <phase duration="3" state="rrrrrrrrrrrrrrrr"/>
        <phase duration="6" state="GGGrrrrGGrrrrrrr"/>
        <phase duration="6" state="GGGrrrrGGrrrrrrr"/>
        <phase duration="3" state="yyyrrrrGGrrrrrrr"/>
        <phase duration="3" state="rrrrrrrGGrrrrrrr"/>
        <phase duration="3" state="rrrrrrrGGGGrrrrr"/>
        <phase duration="6" state="rrrrrrrGGGGrrrrr"/>
        <phase duration="6" state="rrrrrrrGGGGrrrrr"/>
        <phase duration="3" state="rrrrrrryyyyrrrrr"/>
        <phase duration="3" state="rrrrrrrrrrrrrrrr"/>
    </tlLogic>
    <tlLogic id="220" type="static" programID="utopia" offset="0">
        <phase duration="9" state="rrrggGGrGGGGG" minDur="9" maxDur="9"/>
        <phase duration="3" state="rrrggGGrGGGGG" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrggGGrGGGGG" minDur="2" maxDur="2"/>
        <phase duration="3" state="rrrggGGrGGGGG" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrggGGrGGGGG" minDur="2" maxDur="2"/>
        <phase duration="3" state="rrrggGGrGGGGG" minDur="3" maxDur="3"/>
        <phase duration="23" state="rrrggGGrGGGGG" minDur="3" maxDur="69"/>
        <phase duration="3" state="rrrggGGrGGGyy" minDur="3" maxDur="3"/>
        <phase duration="3" state="rrryyyyrGGGrr" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrrrrrGGGrr" minDur="2" maxDur="2"/>
        <phase duration="5" state="GGGrrrrrGGGrr" minDur="5" maxDur="5"/>
        <phase duration="3" state="GGGrrrrrGGGrr" minDur="3" maxDur="3"/>
        <phase duration="2" state="GGGrrrrrGGGrr" minDur="2" maxDur="2"/>
        <phase duration="3" state="GGGrrrrryyyrr" minDur="3" maxDur="3"/>
        <phase duration="2" state="GGGrrrrrrrrrr" minDur="2" maxDur="2"/>
        <phase duration="12" state="GGGrrrrGrrrrr" minDur="12" maxDur="12"/>
        <phase duration="5" state="GGGrrrrGrrrrr" minDur="5" maxDur="5"/>
        <phase duration="3" state="yyyrrrryrrrrr" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrrrrrrrrrr" minDur="2" maxDur="2"/>
    </tlLogic>
    <tlLogic id="221" type="static" programID="utopia" offset="0">
        <phase duration="21" state="GGGggrrGGGGGGGgrrrrGGG" minDur="3" maxDur="84"/>
        <phase duration="12" state="GGGggrrGGGGGGGgrrrrGGG" minDur="12" maxDur="12"/>
        <phase duration="4" state="GGGggrryyyyyyygrrrrGGG" minDur="4" maxDur="4"/>
        <phase duration="4" state="yyyggrrrrrrrrrGrrrrGGG" minDur="4" maxDur="4"/>
        <phase duration="2" state="rrrGGGGrrrrrrrGGGGGggg" minDur="2" maxDur="2"/>
        <phase duration="41" state="rrrGGGGrrrrrrrGGGGGggg" minDur="14" maxDur="41"/>
        <phase duration="18" state="rrrGGGGrrrrrrrGGGGGggg" minDur="18" maxDur="18"/>
        <phase duration="4" state="rrrGGyyrrrrrrrGyyyyggg" minDur="4" maxDur="4"/>
        <phase duration="2" state="rrrGGrrrrrrrrrGrrrrGGG" minDur="2" maxDur="2"/>
        <phase duration="12" state="GGGggrrGGGGGGGgrrrrGGG" minDur="12" maxDur="12"/>
    </tlLogic>
    <tlLogic id="235" type="static" programID="utopia" offset="0">
        <phase duration="30" state="GGGrrrrrrrGGGGGGGGrrggrrr" minDur="14" maxDur="50"/>
        <phase duration="5" state="GGGrrrrrrrGGGGGGGGrrggrrr" minDur="5" maxDur="5"/>
        <phase duration="3" state="GGGGGrrrrrGGGGyyyyrrggrrr" minDur="3" maxDur="3"/>
        <phase duration="5" state="GGGGGrrrrrGGGGrrrrrrGGrrr" minDur="5" maxDur="5"/>
        <phase duration="20" state="GGGGGrrrrrGGGGrrrrrrGGrrr" minDur="7" maxDur="52"/>
        <phase duration="3" state="yyyyyrrrrrGGGGrrrrrrGGrrr" minDur="3" maxDur="3"/>
        <phase duration="3" state="rrrrrrrrrrGGGGrrrrrrGGrrr" minDur="3" maxDur="3"/>
        <phase duration="2" state="rrrrrrrrrryyyyrrrrrrGGrrr" minDur="2" maxDur="2"/>
        <phase duration="1" state="rrrrrrrrrryyyyrrrrrrGGGgg" minDur="1" maxDur="1"/>
        <phase duration="2" state="rrrrrrrrrrrrrrrrrrrrGGGgg" minDur="2" maxDur="2"/>
        <phase duration="13" state="rrrrrGGGGGrrrrrrrrGGgGGgg" minDur="13" maxDur="31"/>
        <phase duration="5" state="rrrrrGGGGGrrrrrrrrGGgGGgg" minDur="5" maxDur="5"/>
        <phase duration="3" state="rrrrryyyyyrrrrrrrryygGyyy" minDur="3" maxDur="3"/>
        <phase duration="4" state="rrrrrrrrrrrrrrrrrrrrGGrrr" minDur="4" maxDur="4"/>
    </tlLogic>
    <tlLogic id="273" type="static" programID="utopia" offset="0">
        <phase duration="11" state="GGgrrrGGg" minDur="6" maxDur="15"/>
        <phase duration="10" state="GGgrrrGGg" minDur="10" maxDur="10"/>
        <phase duration="8" state="GGgrrrGGg" minDur="2" maxDur="35"/>
        <phase duration="3" state="GGgrrryyy" minDur="3" maxDur="3"/>
        <phase duration="15" state="GGGrrrrrr" minDur="3" maxDur="21"/>
        <phase duration="3" state="yyyrrrrrr" minDur="3" maxDur="3"/>
        <phase duration="3" state="rrrrrrrrr" minDur="3" maxDur="3"/>
        <phase duration="7" state="rrrGGGrrr" minDur="6" maxDur="15"/>
        <phase duration="13" state="rrrGGGrrr" minDur="13" maxDur="13"/>
        <phase duration="5" state="rrrGGGrrr" minDur="2" maxDur="26"/>
        <phase duration="3" state="rrryyyrrr" minDur="3" maxDur="3"/>
        <phase duration="3" state="rrrrrrrrr" minDur="3" maxDur="3"/>
    </tlLogic>
</add>

